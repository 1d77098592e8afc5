"""Size of the reformulated SAS+ task after a Factored-NLP Planner run, and the cost of one
Fast Downward call on it (writing, parsing, search).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/compiled_task_size.py --problem work_2 --time-limit 40
"""

import argparse
import time

import ftamp.solvers.fnpp as fnpp
from ftamp.api import solve
from ftamp.symbolic.downward import SEARCH_CONFIGS, FastDownwardConfig, run_fast_downward
from ftamp.symbolic.sas_writer import to_sas


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problem", default="work_2")
    ap.add_argument("--time-limit", type=float, default=40.0)
    ap.add_argument("--search", default="astar-ff", choices=sorted(SEARCH_CONFIGS))
    a = ap.parse_args()
    tasks = []
    orig = fnpp.plan_once

    def recording(task, cfg, dl, stats):
        tasks.append(task)
        return orig(task, cfg, dl, stats)

    fnpp.plan_once = recording
    try:
        solve(a.problem, solver="fnpp_trng", seed=0, time_limit=a.time_limit, trajectory=False)
    finally:
        fnpp.plan_once = orig
    t = tasks[-1]
    print(f"{len(tasks)} planner calls; last task: {len(t.variables)} variables, "
          f"{len(t.operators)} operators, {sum(len(o.effects) for o in t.operators)} effects")
    t0 = time.perf_counter()
    text = to_sas(t)
    print(f"to_sas {time.perf_counter() - t0:.2f} s, {len(text) // 1024} KiB")
    r = run_fast_downward(t, FastDownwardConfig(search=a.search, time_limit_s=60), sas_text=text)
    print(f"Fast Downward ({a.search}): {r.status.value}, {r.time_s:.2f} s, plan length "
          f"{len(r.plan or [])}")


if __name__ == "__main__":
    main()
