"""Time per solve of the peer benchmark's keyframe graphs from the same seeded starts, best of
``--repeat`` passes, with the evaluation count — for code versions that must keep the iterates
(equal counts) and only make each evaluation cheaper:

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=<src>:. .venv/bin/python bench/nlp_solve_time.py \
        --problems pntc_pick,pntc_pick_place,pntc_handover,pntc_tower6 --seeds 20 --repeat 3

Prints per graph the mean and median wall time per solve over the seeds (each the best of the
passes) and the total number of evaluations. Same options as ``python -m bench.nlp`` (tol 1e-4,
30 s per solve); the wall clock of one pass is noisy on a shared machine, the best of several
less so.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from bench.nlp.problems import PROBLEMS
from ftamp.nlp import ALConfig, AugmentedLagrangian, sample_values


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problems", default="pntc_pick,pntc_pick_place,pntc_handover,pntc_tower6")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tol", type=float, default=1e-4)
    a = ap.parse_args()
    for name in a.problems.split(","):
        if name not in PROBLEMS:
            raise SystemExit(f"unknown graph '{name}' (known: {', '.join(sorted(PROBLEMS))})")
        nlp = PROBLEMS[name]()
        inits = [sample_values(nlp, np.random.default_rng(s)) for s in range(a.seeds)]
        best = [float("inf")] * a.seeds
        evals = solved = 0
        for rep in range(max(1, a.repeat)):
            for s, init in enumerate(inits):
                t = time.perf_counter()
                r = AugmentedLagrangian(ALConfig(tol=a.tol, time_limit=30.0)).solve(nlp, init=init, seed=s)
                best[s] = min(best[s], time.perf_counter() - t)
                if rep == 0:
                    evals += r.evaluations
                    solved += r.max_violation <= 1e-3
        print(f"{name}: mean {1e3 * statistics.fmean(best):.1f} ms, median "
              f"{1e3 * statistics.median(best):.1f} ms per solve; {solved}/{a.seeds} within 1e-3, "
              f"{evals} evaluations", flush=True)


if __name__ == "__main__":
    main()
