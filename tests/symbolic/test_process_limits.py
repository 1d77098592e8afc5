"""run_process' two limits: ``cpu_limit_s`` stops a process that has used that much CPU time
(RLIMIT_CPU), however long it waited; ``timeout_s`` is wall-clock. A fallback stage of the task
planner is budgeted in CPU time, so the stage that answers does not depend on the machine's
load."""

import sys

from ftamp.symbolic._process import run_process
from ftamp.symbolic.downward import PlannerStatus, status_from_exit_code


def test_a_busy_process_is_stopped_by_its_cpu_limit(tmp_path):
    out = run_process([sys.executable, "-c", "while True: pass"], stdin_text=None, cwd=tmp_path,
                      timeout_s=30, memory_limit_mb=None, cpu_limit_s=0.5)
    assert not out.timed_out                  # not the wall-clock limit ...
    assert out.time_s < 10
    assert status_from_exit_code(out.returncode) is PlannerStatus.TIMEOUT   # ... but SIGXCPU


def test_a_waiting_process_is_not_stopped_by_its_cpu_limit(tmp_path):
    out = run_process([sys.executable, "-c", "import time; time.sleep(1.5); print('done')"],
                      stdin_text=None, cwd=tmp_path, timeout_s=30, memory_limit_mb=None,
                      cpu_limit_s=1)
    assert out.returncode == 0 and out.stdout.strip() == "done" and out.time_s >= 1.5


def test_the_wall_clock_limit_still_applies(tmp_path):
    out = run_process([sys.executable, "-c", "import time; time.sleep(30)"], stdin_text=None,
                      cwd=tmp_path, timeout_s=0.5, memory_limit_mb=None, cpu_limit_s=10)
    assert out.timed_out and out.time_s < 10
