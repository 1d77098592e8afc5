"""rai's LGP solver (``rai_lgp``) beside ours on the same problems, in one store.

Each run is its own process (``--one``): it solves one problem with one solver and seed, runs
the independent validator on **every motion a solver returns** (for ``rai_lgp`` also the ones
rai's own flag calls infeasible, and the ones our validator rejects), and records its own peak
memory together with its children's (rai's subprocess). A problem with an action rai cannot
express is recorded as ``unsupported`` with the action's name (rai's exit 2). Columns of the
table, per problem × solver over the seeds:

* **solved+valid**: runs whose solver answered ``solved`` and whose motion the validator
  accepted (a motion rai returns that the validator rejects counts as not solved);
* **motion**: runs that returned a motion at all; **rai ok**: of those, how many rai's own
  ``feasible`` flag accepted (rai only);
* **time**: mean wall time of the solved+valid runs (all runs when none is); **mem**: the
  largest peak memory (MiB) of the runs, the solver's process and its children;
* **faster**: on the problems both solve, the runs of our solver faster than rai's median.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python -m bench.rai_peer \\
        --problems pick_place,two_robot_stack,lab_1,packed_3,packed_5 \\
        --solvers rai_lgp,fnpp_trng --seeds 1 --time-limit 100 \\
        --store out/bench/rai_peer.jsonl --table out/bench/rai_peer.md

An interrupted run resumes from the store (a job whose key is in it is not run again). Bad
input (an unknown problem or solver, seeds < 1) is exit 2 before anything runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path


def run_one(problem: str, solver: str, seed: int, time_limit: float) -> dict:
    from ftamp.benchmarks.harness import load_bench_problem
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.solvers import SolverConfig, get_solver
    from ftamp.solvers.peers.rai_export import Unsupported
    from ftamp.validate import validate_solution

    prob = load_bench_problem(problem)
    dom = domain_from_problem(prob)
    rec = {"problem": prob.name, "solver": solver, "seed": seed, "time_limit": time_limit}
    t = time.perf_counter()
    try:
        sol = get_solver(solver).solve(dom, SolverConfig(time_limit=time_limit, seed=seed),
                                       problem_name=prob.name)
    except Unsupported as exc:
        rec.update(status="unsupported", unsupported=exc.action, message=str(exc),
                   wall_s=time.perf_counter() - t, motion=False, solved=False, validated=None)
        return rec
    wall = time.perf_counter() - t
    motion = bool(sol.keyframes)
    validated, kinds, first = None, {}, None
    if motion:
        # the motion itself (a rejected rai motion is kept with status no_plan)
        rep = validate_solution(dom, dataclasses.replace(sol, status="solved"))
        validated = bool(rep.ok)
        for v in rep.violations:
            kinds[v.kind] = kinds.get(v.kind, 0) + 1
        first = str(rep.violations[0]) if rep.violations else None
    rec.update(status=str(sol.status), solved=bool(sol.solved and validated), motion=motion,
               validated=validated, violations=kinds, first_violation=first,
               rai_feasible=sol.stats.get("rai_feasible"), time_s=sol.time_s, wall_s=wall,
               plan=sol.plan, message=sol.message[:300])
    return rec


def _one_main(argv) -> int:
    problem, solver, seed, limit = argv
    rec = run_one(problem, solver, int(seed), float(limit))
    me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rec["mem_mb"] = round(max(me, kids) / 1024.0, 1)
    print(json.dumps(rec))
    return 0


def _key(p, s, seed, t) -> str:
    return f"{p}/{s}/time_limit={t:g}/seed={seed}"


def table(records: list[dict], problems: list[str], solvers: list[str]) -> str:
    by = {}
    for r in records:
        by.setdefault((r["problem"], r["solver"]), []).append(r)
    lines = ["| problem | " + " | ".join(
        f"{s}: solved+valid / motion{' / rai ok' if s == 'rai_lgp' else ''} · time [s] · mem [MiB]"
        for s in solvers) + " |", "|---|" + "---|" * len(solvers)]
    for p in problems:
        cells = []
        for s in solvers:
            rs = by.get((p, s), [])
            if not rs:
                cells.append("—")
                continue
            if all(r["status"] == "unsupported" for r in rs):
                cells.append(f"unsupported: {rs[0]['unsupported']}")
                continue
            ok = [r for r in rs if r["solved"]]
            mot = [r for r in rs if r["motion"]]
            ts = [r["wall_s"] for r in (ok or rs)]
            mem = max(r.get("mem_mb", 0.0) for r in rs)
            rai = (f" / {sum(1 for r in mot if r.get('rai_feasible'))}" if s == "rai_lgp" else "")
            cells.append(f"{len(ok)}/{len(rs)} / {len(mot)}{rai} · "
                         f"{statistics.mean(ts):.1f}{'' if ok else ' (unsolved)'} · {mem:.0f}")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    lines.append("")
    lines += summary(by, problems, solvers)
    return "\n".join(lines) + "\n"


def summary(by: dict, problems: list[str], solvers: list[str]) -> list[str]:
    """The issue's comparison per solver against ``rai_lgp``: problems with at least one run
    solved and validated, and on the problems both solve, how many of the solver's solved runs
    were faster than rai's median solved run."""
    def solved(p, s):
        return [r for r in by.get((p, s), []) if r["solved"]]

    out = []
    for s in solvers:
        mine = [p for p in problems if solved(p, s)]
        line = f"* {s}: solved and validated on {len(mine)} of {len(problems)} problems"
        if s != "rai_lgp" and "rai_lgp" in solvers:
            both = [p for p in mine if solved(p, "rai_lgp")]
            fast = n = 0
            for p in both:
                med = statistics.median(r["wall_s"] for r in solved(p, "rai_lgp"))
                runs = solved(p, s)
                n += len(runs)
                fast += sum(r["wall_s"] < med for r in runs)
            line += (f"; both solve {len(both)}" +
                     (f", its runs faster than rai's median on them: {fast} of {n}" if n else ""))
        out.append(line)
    return out


def main(argv=None) -> int:
    if argv is None:
        argv = sys.argv[1:]
    if argv and argv[0] == "--one":
        return _one_main(argv[1:])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", default="pick_place,two_robot_stack,lab_1,packed_3,packed_5")
    ap.add_argument("--solvers", default="rai_lgp,fnpp_trng")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=100.0)
    ap.add_argument("--store", type=Path, default=Path("out/bench/rai_peer.jsonl"))
    ap.add_argument("--table", type=Path, default=None)
    a = ap.parse_args(argv)
    from ftamp.benchmarks import named_problem
    from ftamp.errors import InputError
    from ftamp.solvers import get_solver

    problems = [p for p in a.problems.split(",") if p]
    solvers = [s for s in a.solvers.split(",") if s]
    try:
        if a.seeds < 1:
            raise InputError("seeds must be at least 1", field="--seeds", value=a.seeds)
        for p in problems:
            named_problem(p)
        for s in solvers:
            get_solver(s)
    except InputError as exc:
        print(f"rai_peer: {exc}", file=sys.stderr)
        return 2
    a.store.parent.mkdir(parents=True, exist_ok=True)
    done = {}
    if a.store.is_file():
        for line in a.store.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[_key(r["problem"], r["solver"], r["seed"], r["time_limit"])] = r
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    for p in problems:
        for seed in range(a.seeds):
            for s in solvers:
                k = _key(p, s, seed, a.time_limit)
                if k in done:
                    continue
                cmd = [sys.executable, "-m", "bench.rai_peer", "--one", p, s, str(seed),
                       str(a.time_limit)]
                try:
                    res = subprocess.run(cmd, capture_output=True, text=True, env=env,
                                         timeout=a.time_limit + 120)
                    rec = json.loads(res.stdout.strip().splitlines()[-1])
                except (subprocess.TimeoutExpired, IndexError, json.JSONDecodeError) as exc:
                    rec = {"problem": p, "solver": s, "seed": seed, "time_limit": a.time_limit,
                           "status": "error", "solved": False, "motion": False,
                           "validated": None, "wall_s": a.time_limit,
                           "message": f"the run's process failed: {type(exc).__name__}"}
                done[k] = rec
                with a.store.open("a") as f:
                    f.write(json.dumps(rec) + "\n")
                print(f"{k}: {rec['status']} solved={rec['solved']} motion={rec['motion']} "
                      f"validated={rec['validated']} wall={rec.get('wall_s', 0):.1f}s "
                      f"mem={rec.get('mem_mb')}", file=sys.stderr)
    recs = [r for r in done.values() if r["problem"] in problems and r["solver"] in solvers
            and r["seed"] < a.seeds and r["time_limit"] == a.time_limit]
    t = table(recs, problems, solvers)
    if a.table:
        a.table.parent.mkdir(parents=True, exist_ok=True)
        a.table.write_text(t)
    sys.stdout.write(t)
    return 0


if __name__ == "__main__":
    sys.exit(main())
