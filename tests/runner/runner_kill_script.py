"""Run 20 sleeping jobs into a store; the kill/resume test SIGKILLs this process midway.

Usage: python runner_kill_script.py STORE PID_DIR [hang]

With ``hang`` it runs one job that starts a grandchild and hangs instead (to check that the
workers of a killed run do not outlive it).
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def main() -> None:
    from ftamp.runner import Job, LocalPool, run_jobs

    store, pid_dir = sys.argv[1], sys.argv[2]
    if sys.argv[3:] == ["hang"]:
        jobs = [Job("hang", "runner_jobs_for_tests:hang_with_child", {"pid_dir": pid_dir})]
    else:
        jobs = [Job(f"kill/seed={i}", "runner_jobs_for_tests:sleep_job",
                    {"i": i, "seconds": 0.2, "pid_dir": pid_dir}) for i in range(20)]
    run_jobs(jobs, store, LocalPool(workers=2, timeout_s=60, pythonpath=[HERE]))


if __name__ == "__main__":
    main()
