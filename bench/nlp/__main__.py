"""``python -m bench.nlp``: ours vs peer solvers on the keyframe NLPs of :mod:`bench.nlp.problems`.

For every problem × solver × seed, the same initial values
``sample_values(nlp, np.random.default_rng(seed))`` go to every solver. Success = max violation
≤ 1e-3 *by our assembly* at the returned point; time = wall time of the solve call (setup of the
peer's problem object included, NLP construction excluded). Prints a markdown table (success
rate, median time over all runs and over the successful ones, ratio of each peer's median time to
ours) and writes every run to ``out/bench_nlp.json``. ``--komo`` adds rai's native KOMO on the
pick-and-place keyframes (:mod:`bench.nlp.komo_pick_place`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from bench.nlp.problems import PROBLEMS
from ftamp.nlp import ALConfig, Assembly, sample_values, solve
from ftamp.nlp.peers import PEERS, available_peers

SUCCESS_TOL = 1e-3


def _ours(options):
    def run(nlp, init, tol, time_limit):
        r = solve(nlp, init, seed=0, tol=tol, time_limit=time_limit, **options)
        return _record(r)
    return run


def _record(r):
    return {"status": r.status.value, "max_violation": r.max_violation, "time_s": r.time_s,
            "evaluations": r.evaluations, "message": r.message}


def _peer(name):
    f = PEERS[name]

    def run(nlp, init, tol, time_limit):
        return _record(f(nlp, init, tol=tol, time_limit=time_limit))
    return run


def _verify(nlp, values) -> float:
    a = Assembly(nlp)
    v = a.factor_violations(a.evaluate(a.to_vector(values), jac=False).r)
    return float(v.max()) if v.size else 0.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.nlp", description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--seeds-per-problem", default="tower6=5",
                    help="overrides, e.g. 'tower6=5,handover=10' ('' for none)")
    ap.add_argument("--solvers", default="ours,rai,slsqp,ipopt")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--tol", type=float, default=1e-4)
    ap.add_argument("--time-limit", type=float, default=30.0, help="per solve, seconds")
    ap.add_argument("--ours-option", action="append", default=[], metavar="FIELD=VALUE",
                    help="ALConfig field for our solver, e.g. damping_update=gain_ratio (repeatable)")
    ap.add_argument("--komo", action="store_true", help="also time rai's KOMO on pick_place")
    ap.add_argument("--out", default="out/bench_nlp.json")
    args = ap.parse_args(argv)

    ours_options = {}
    for item in args.ours_option:
        k, _, v = item.partition("=")
        if k not in {f.name for f in dataclasses.fields(ALConfig)}:
            ap.error(f"--ours-option {item!r}: ALConfig has no field {k!r}")
        try:
            ours_options[k] = json.loads(v)
        except ValueError:
            ours_options[k] = v
    avail = available_peers()
    solvers = [s.strip() for s in args.solvers.split(",") if s.strip()]
    runners = {}
    for s in solvers:
        if s == "ours":
            runners[s] = _ours(ours_options)
        elif s in PEERS:
            if avail.get(s):
                print(f"skipping {s}: {avail[s]}", file=sys.stderr)
                continue
            runners[s] = _peer(s)
        else:
            ap.error(f"unknown solver {s!r} (known: ours, {', '.join(PEERS)})")
    probs = [p.strip() for p in args.problems.split(",") if p.strip()]
    for p in probs:
        if p not in PROBLEMS:
            ap.error(f"unknown problem {p!r} (known: {', '.join(PROBLEMS)})")
    per = {}
    for item in filter(None, (s.strip() for s in args.seeds_per_problem.split(","))):
        k, v = item.split("=")
        per[k] = int(v)

    runs = []
    t_all = time.perf_counter()
    for p in probs:
        nlp = PROBLEMS[p]()
        for seed in range(min(args.seeds, per.get(p, args.seeds))):
            init = sample_values(nlp, np.random.default_rng(seed))
            for s, run in runners.items():
                rec = run(nlp, init, args.tol, args.time_limit)
                rec.update(problem=p, solver=s, seed=seed,
                           success=bool(rec["max_violation"] <= SUCCESS_TOL
                                        and rec["status"] not in ("timeout", "time_limit")))
                runs.append(rec)
                print(f"{p:11s} seed {seed:2d} {s:6s} {rec['status']:11s} viol {rec['max_violation']:.1e} "
                      f"{rec['time_s'] * 1e3:9.1f} ms", file=sys.stderr, flush=True)
    komo = None
    if args.komo:
        from bench.nlp.komo_pick_place import run_komo
        komo = run_komo(seeds=args.seeds)

    lines = [f"| problem | n / m | solver | success | median time [ms] | median time, successes [ms] "
             f"| ratio to ours | evaluations (sum) |", "|---|---|---|---|---|---|---|---|"]
    for p in probs:
        a = Assembly(PROBLEMS[p]())
        med = {}
        for s in runners:
            rs = [r for r in runs if r["problem"] == p and r["solver"] == s]
            med[s] = float(np.median([r["time_s"] for r in rs])) if rs else float("nan")
        for s in runners:
            rs = [r for r in runs if r["problem"] == p and r["solver"] == s]
            ok = [r for r in rs if r["success"]]
            mo = float(np.median([r["time_s"] for r in ok])) * 1e3 if ok else float("nan")
            ratio = med[s] / med["ours"] if "ours" in med and med["ours"] > 0 else float("nan")
            lines.append(f"| {p} | {a.n} / {a.m} | {s} | {len(ok)}/{len(rs)} | {med[s] * 1e3:.1f} "
                         f"| {mo:.1f} | {ratio:.2f} | {sum(r['evaluations'] or 0 for r in rs)} |")
    if komo is not None:
        lines.append(f"| pick_place (KOMO's own model) | {komo['n']} / – | rai KOMO | "
                     f"{komo['success']}/{komo['runs']} | {komo['median_time_s'] * 1e3:.1f} | "
                     f"{komo['median_time_success_s'] * 1e3:.1f} | solve() alone: "
                     f"{komo['median_solve_time_s'] * 1e3:.1f} ms | – |")
    print("\n".join(lines))
    print(f"\nsuccess = max violation ≤ {SUCCESS_TOL:g} by our assembly; tol={args.tol:g}, "
          f"time limit {args.time_limit:g} s per solve (timeout = failure); "
          f"total {time.perf_counter() - t_all:.0f} s; python {platform.python_version()}, "
          f"{platform.machine()}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"args": vars(args), "runs": runs, "komo": komo,
                               "table": lines}, indent=1))
    print(f"runs written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
