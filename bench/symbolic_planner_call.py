"""Per-call time of the Fast Downward adapter on a mid-size SAS+ task.

Run: .venv/bin/python bench/symbolic_planner_call.py [--repeats 30]

Task: ftamp.symbolic.examples.stacking_task(6, table_regions=2) (6 objects, 2 robots, 14
variables, 180 operators, 12-step plan). Reports the median wall time of
  * to_sas(task)                        -- writing the SAS+ text,
  * the bare search binary (subprocess.run, SAS+ on stdin, lama-first),
  * run_fast_downward(task)             -- write + run + parse + validate, lama-first,
  * forbid_sequence + run_fast_downward -- one conflict added first,
  * topk_symk(task, 10).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from ftamp.symbolic import (LAMA_FIRST, find_downward_binary, forbid_sequence, run_fast_downward,
                            to_sas, topk_symk)
from ftamp.symbolic.examples import stacking_task


def median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1000 * statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=30)
    args = ap.parse_args()
    task = stacking_task(6, table_regions=2)
    text = to_sas(task)
    binary = str(find_downward_binary())
    tmp = tempfile.mkdtemp()

    def bare():
        subprocess.run([binary, "--search", LAMA_FIRST, "--internal-plan-file",
                        str(Path(tmp) / "plan")], input=text, text=True, capture_output=True,
                       check=True, timeout=60)

    conflict = [{"parent_A": "table", "parent_B": "W"}, {"parent_B": "A"}]
    res = run_fast_downward(task)
    print(f"task: {len(task.variables)} variables, {len(task.operators)} operators, "
          f"plan length {len(res.plan)}; repeats {args.repeats}")
    print(f"to_sas                      {median_ms(lambda: to_sas(task), args.repeats):8.2f} ms")
    print(f"bare binary (lama-first)    {median_ms(bare, args.repeats):8.2f} ms")
    print(f"run_fast_downward           {median_ms(lambda: run_fast_downward(task), args.repeats):8.2f} ms")
    print(f"forbid_sequence alone       "
          f"{median_ms(lambda: forbid_sequence(task, conflict), args.repeats):8.2f} ms")
    print(f"forbid_sequence + run_fd    "
          f"{median_ms(lambda: run_fast_downward(forbid_sequence(task, conflict)), args.repeats):8.2f} ms")
    print(f"topk_symk k=10              "
          f"{median_ms(lambda: topk_symk(task, 10), max(3, args.repeats // 10)):8.2f} ms")


if __name__ == "__main__":
    main()
