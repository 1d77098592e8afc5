"""The Factored-NLP Planner with and without the learned conflict proposals, side by side on
the same problems in one process (thesis ch. 9, "Integration in a Conflict-Based TAMP Planner").

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/conflicts_planner.py lab_1 lab_2 ... \\
        [--model default|PATH] [--seeds 0,1] [--time-limit 120] [--trajectory]

Per problem and seed: status, time, NLP solves (all / infeasible) and conflicts of
``fnpp_trng`` and of ``fnpp_trng`` with ``gnn_model`` (= ``fnpp_trng_gnn`` for ``default``),
then the sums over the solved runs. Keyframes only unless ``--trajectory`` (the learned part
only changes the conflict extraction). The model is loaded (and torch imported) once, before
the first timed run.
"""

from __future__ import annotations

import argparse

from ftamp import api
from ftamp.solvers.fnpp import _proposer


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problems", nargs="+")
    ap.add_argument("--model", default="default")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--trajectory", action="store_true")
    args = ap.parse_args()
    _proposer(args.model)                      # torch and the model, outside the timings
    variants = {"fnpp_trng": {}, "gnn": {"gnn_model": args.model}}
    totals = {v: [0.0, 0, 0, 0] for v in variants}
    print(f"{'problem':14s} {'seed':>4s} | " + " | ".join(
        f"{v:>9s}: status   time  NLPs (inf) confl" for v in variants))
    for prob in args.problems:
        for seed in (int(s) for s in args.seeds.split(",")):
            cells = []
            for v, opts in variants.items():
                sol = api.solve(prob, solver="fnpp_trng", seed=seed, time_limit=args.time_limit,
                                trajectory=args.trajectory, options=opts)
                st = sol.stats
                cells.append(f"{'':9s}  {sol.status.value:7s} {sol.time_s:6.1f} "
                             f"{st['nlp_calls']:5d} ({st['nlp_infeasible']:4d}) "
                             f"{len(sol.conflicts):5d}")
                if sol.solved:
                    t = totals[v]
                    t[0] += sol.time_s
                    t[1] += st["nlp_calls"]
                    t[2] += st["nlp_infeasible"]
                    t[3] += 1
            print(f"{prob:14s} {seed:4d} | " + " | ".join(cells), flush=True)
    print()
    for v, (t, n, ni, k) in totals.items():
        print(f"{v:10s} solved {k:3d}  time {t:8.1f} s  NLPs {n:6d} (infeasible {ni})")


if __name__ == "__main__":
    main()
