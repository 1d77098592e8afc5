"""The MCTS keyframe sampler inside the solvers (thesis ch. 6, "use inside TAMP"): each solver
on the same problems and seeds with and without ``--option warm_start=FILE`` (a Tree-warm file
of the problems' family), every solution validated.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/sampling.py \\
        --problems sample_handover_0,sample_handover_1,sample_handover_2,sample_handover_3 \\
        --methods tree --budget 30 --save-warm-start out/sampling/handover.warm.json
    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/sampling_keyframes.py \\
        --warm-start out/sampling/handover.warm.json \\
        --problems sample_handover_4,sample_handover_5,sample_handover_6,sample_handover_7 \\
        --solvers given_plan,meta_opt --seeds 3

``given_plan`` solves each problem's fixed plan; any other solver plans. Per solver and
setting: runs solved and validated, mean and median time, NLPs, and how often the sampler was
asked (``warm_matched``) and answered (``warm_solved``). ``--trajectory`` solves the motions
too (the trajectory phase's retries then ask the sampler for other keyframes).
"""

from __future__ import annotations

import argparse
import datetime
import platform
import statistics
import sys

from ftamp import api


def run(args) -> str:
    problems = [p for p in args.problems.split(",") if p]
    solvers = [s for s in args.solvers.split(",") if s]
    settings = (("random starts", {}), ("MCTS keyframe sampler", {"warm_start": args.warm_start}))
    rows = []
    for solver in solvers:
        for label, options in settings:
            times, nlps, ok, matched, answered, runs = [], [], 0, 0, 0, 0
            for name in problems:
                prob = api.load(name)
                for seed in range(args.seeds):
                    kw = ({"plan": list(prob.plan)} if solver == "given_plan"
                          else {"solver": solver})
                    sol = api.solve(prob, seed=seed, time_limit=args.time_limit,
                                    trajectory=args.trajectory, options=dict(options), **kw)
                    runs += 1
                    good = sol.solved and api.validate(prob, sol).ok
                    ok += good
                    times.append(sol.time_s)
                    nlps.append(sol.stats.get("nlp_calls", 0))
                    matched += sol.stats.get("warm_matched", 0)
                    answered += sol.stats.get("warm_solved", 0)
                    print(f"# {solver} {label} {name} seed {seed}: {sol.status.value}"
                          f"{' validated' if good else ''}, {sol.time_s:.2f} s", file=sys.stderr)
            rows.append((solver, label, ok, runs, statistics.mean(times),
                         statistics.median(times), statistics.mean(nlps),
                         matched if options else None, answered if options else None))
    lines = [f"Problems {', '.join(problems)}; seeds 0–{args.seeds - 1}; time limit "
             f"{args.time_limit:g} s; {'with' if args.trajectory else 'keyframes only, no'} "
             f"trajectories; warm-start file `{args.warm_start}`.", "",
             "| solver | keyframes from | solved and validated | mean s | median s | NLPs | "
             "sampler asked / answered |", "|---|---|---:|---:|---:|---:|---:|"]
    for solver, label, ok, runs, mean, med, nlp, m, a in rows:
        lines.append(f"| {solver} | {label} | {ok} / {runs} | {mean:.2f} | {med:.2f} | "
                     f"{nlp:.1f} | {'–' if m is None else f'{m} / {a}'} |")
    lines += ["", f"{datetime.date.today().isoformat()}, {platform.machine()}, "
              f"Python {platform.python_version()}"]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--warm-start", required=True, help="a Tree-warm file of the family")
    ap.add_argument("--problems", required=True, help="comma-separated problems of that family")
    ap.add_argument("--solvers", default="given_plan,meta_opt",
                    help="comma-separated (default given_plan,meta_opt)")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0 … N−1 (default 3)")
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds per run (default 60)")
    ap.add_argument("--trajectory", action="store_true", help="solve the motions too")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.time_limit <= 0:
        ap.error("--seeds must be ≥ 1 and --time-limit > 0")
    print(run(args))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
