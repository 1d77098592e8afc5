"""LocalPool and run_jobs: records, progress, resume, error/timeout statuses, no orphans,
and a run that is SIGKILLed midway and then resumed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from ftamp.errors import InputError
from ftamp.runner import (RECORD_FIELDS, Job, LocalPool, ResultStore, read_records,
                          run_job_in_subprocess, run_jobs, sweep_stale_job_dirs)
from runner_test_helpers import HERE, kill_leftovers, live_children, pid_alive

MOD = "runner_jobs_for_tests"
PYPATH = [str(HERE)]


def _pool(**kw) -> LocalPool:
    kw.setdefault("workers", 2)
    kw.setdefault("timeout_s", 60)
    return LocalPool(pythonpath=PYPATH, **kw)


def _square_jobs(n: int) -> list[Job]:
    return [Job(f"sq/x={i}", f"{MOD}:square", {"x": i}) for i in range(n)]


def _wait_until(pred, limit_s: float, what: str) -> None:
    """Poll ``pred`` until true; fail the test (not a speed check: a hang guard) after limit_s."""
    deadline = time.monotonic() + limit_s
    while not pred():
        if time.monotonic() > deadline:
            pytest.fail(f"gave up waiting for {what} after {limit_s} s")
        time.sleep(0.02)


def test_run_jobs_writes_one_record_per_job_and_reports_progress(tmp_path):
    calls = []
    summary = run_jobs(_square_jobs(5), tmp_path / "r.jsonl", _pool(),
                       progress=lambda done, total, rec: calls.append((done, total, rec["key"])))
    assert (summary.total, summary.skipped, summary.ran, summary.ok) == (5, 0, 5, 0 + 5)
    assert [c[0] for c in calls] == [1, 2, 3, 4, 5] and {c[1] for c in calls} == {5}
    records = {r["key"]: r for r in read_records(tmp_path / "r.jsonl")}
    assert set(records) == {f"sq/x={i}" for i in range(5)} == {c[2] for c in calls}
    for i in range(5):
        rec = records[f"sq/x={i}"]
        assert tuple(rec) == RECORD_FIELDS
        assert rec["status"] == "ok" and rec["error"] is None
        assert rec["result"] == {"x": i, "square": i * i}
        assert rec["kwargs"] == {"x": i} and rec["fn"] == f"{MOD}:square"
        assert rec["timeout_s"] == 60.0 and rec["wall_s"] > 0
        assert rec["started_at"] <= rec["finished_at"]
    assert live_children(os.getpid()) == []


def test_resume_after_an_interrupted_run_has_no_duplicates_and_no_losses(tmp_path):
    path = tmp_path / "r.jsonl"
    jobs = _square_jobs(8)

    class Stop(Exception):
        pass

    def stop_after_3(done, total, rec):
        if done == 3:
            raise Stop("stopped after 3 jobs")

    with pytest.raises(Stop, match="stopped after 3 jobs"):
        run_jobs(jobs, path, _pool(), progress=stop_after_3)
    first = read_records(path)
    assert len(first) == 3
    assert live_children(os.getpid()) == []  # the interrupted run killed its running jobs

    seen = []
    summary = run_jobs(jobs, path, _pool(), progress=lambda d, t, r: seen.append(r["key"]))
    assert (summary.skipped, summary.ran, summary.ok) == (3, 5, 5)
    assert not set(seen) & {r["key"] for r in first}  # stored jobs were not run again
    final = read_records(path)
    assert final[:3] == first
    assert sorted(r["key"] for r in final) == sorted(j.key for j in jobs)
    assert len(path.read_bytes().splitlines()) == 8

    again = run_jobs(jobs, path, _pool())
    assert (again.skipped, again.ran) == (8, 0)
    assert read_records(path) == final


def test_run_jobs_accepts_an_open_store_and_leaves_it_open(tmp_path):
    with ResultStore(tmp_path / "r.jsonl") as store:
        run_jobs(_square_jobs(2), store, _pool())
        assert not store.closed and store.done_keys() == {"sq/x=0", "sq/x=1"}


def test_error_statuses_never_stop_the_run(tmp_path):
    jobs = [
        Job("raise", f"{MOD}:fail", {"message": "boom 42"}),
        Job("not_json", f"{MOD}:not_json", {}),
        Job("crash", f"{MOD}:crash", {"code": 3}),
        Job("no_module", "no_such_module_for_ftamp:fn", {}),
        Job("bad_kwargs", f"{MOD}:square", {"y": 1}),
        Job("fine", f"{MOD}:square", {"x": 2}),
    ]
    summary = run_jobs(jobs, tmp_path / "r.jsonl", _pool(workers=3))
    assert (summary.ok, summary.error, summary.timeout) == (1, 5, 0)
    recs = {r["key"]: r for r in read_records(tmp_path / "r.jsonl")}
    assert recs["fine"]["status"] == "ok" and recs["fine"]["result"]["square"] == 4
    for key in ("raise", "not_json", "crash", "no_module", "bad_kwargs"):
        assert recs[key]["status"] == "error" and recs[key]["result"] is None
    assert "Traceback" in recs["raise"]["error"]
    assert "ValueError: boom 42" in recs["raise"]["error"]
    assert "not JSON-serialisable" in recs["not_json"]["error"]
    assert "exited with code 3" in recs["crash"]["error"]
    assert "about to crash" in recs["crash"]["error"]  # the output tail is kept
    assert "UnknownNameError" in recs["no_module"]["error"]
    assert "TypeError" in recs["bad_kwargs"]["error"]


def test_timeout_kills_the_whole_process_group(tmp_path):
    pid_dir = tmp_path / "pids"
    pid_dir.mkdir()
    jobs = [Job("hang", f"{MOD}:hang_with_child", {"pid_dir": str(pid_dir)}),
            Job("quick", f"{MOD}:square", {"x": 1})]
    summary = run_jobs(jobs, tmp_path / "r.jsonl", _pool(timeout_s=3))
    assert (summary.ok, summary.timeout) == (1, 1)
    rec = {r["key"]: r for r in read_records(tmp_path / "r.jsonl")}["hang"]
    assert rec["status"] == "timeout" and rec["result"] is None and rec["timeout_s"] == 3.0
    assert "timed out after 3 s" in rec["error"] and rec["wall_s"] >= 3.0
    try:
        pids = {n: int((pid_dir / f"{n}.pid").read_text()) for n in ("worker", "grandchild")}
        # The grandchild was reparented away from us, so it is not reaped by us: check it is gone.
        _wait_until(lambda: not any(pid_alive(p) for p in pids.values()), 10,
                    f"the timed-out job's processes {pids} to disappear")
    finally:
        kill_leftovers(pid_dir)
    assert live_children(os.getpid()) == []


def test_a_job_timeout_overrides_the_pool_default(tmp_path):
    jobs = [Job("short", f"{MOD}:sleep_job", {"i": 0, "seconds": 30}, timeout_s=0.5)]
    summary = run_jobs(jobs, tmp_path / "r.jsonl", _pool(timeout_s=600))
    assert summary.timeout == 1
    assert read_records(tmp_path / "r.jsonl")[0]["timeout_s"] == 0.5


def test_run_job_in_subprocess_is_the_blocking_single_job_form():
    rec = run_job_in_subprocess(Job("one", f"{MOD}:square", {"x": 7}), pythonpath=PYPATH)
    assert rec["status"] == "ok" and rec["result"]["square"] == 49 and rec["timeout_s"] is None


def test_log_dir_keeps_the_worker_output(tmp_path):
    run_jobs([Job("a/b=1", f"{MOD}:crash", {"code": 1})], tmp_path / "r.jsonl",
             _pool(log_dir=tmp_path / "logs"))
    assert "about to crash" in (tmp_path / "logs" / "a_b=1.log").read_text()


def test_misuse_raises_typed_errors(tmp_path):
    with pytest.raises(InputError, match="duplicate"):
        run_jobs(_square_jobs(2) * 2, tmp_path / "r.jsonl", _pool())
    with pytest.raises(InputError, match="Job"):
        run_jobs([{"key": "a"}], tmp_path / "r.jsonl", _pool())  # type: ignore[list-item]
    with pytest.raises(InputError, match="executor"):
        run_jobs(_square_jobs(1), tmp_path / "r.jsonl", executor=object())  # type: ignore
    for bad in (0, -2, 1.5, True):
        with pytest.raises(InputError, match="workers"):
            LocalPool(workers=bad)
    with pytest.raises(InputError, match="timeout_s"):
        LocalPool(timeout_s=0)
    with pytest.raises(InputError, match="pythonpath"):
        LocalPool(pythonpath="/not/a/list")
    assert not (tmp_path / "r.jsonl").exists() or read_records(tmp_path / "r.jsonl") == []


def test_sigkill_midway_then_resume_gives_exactly_all_records(tmp_path):
    store, pid_dir = tmp_path / "kill.jsonl", tmp_path / "pids"
    pid_dir.mkdir()
    cmd = [sys.executable, str(HERE / "runner_kill_script.py"), str(store), str(pid_dir)]
    tmp = tmp_path / "tmp"  # the runs' TMPDIR, to see that no job folder is left behind
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    proc = subprocess.Popen(cmd, start_new_session=True, env=env)
    try:
        def three_stored() -> bool:
            if proc.poll() is not None:
                pytest.fail(f"the run ended (rc {proc.returncode}) before it could be killed")
            return store.exists() and len(read_records(store)) >= 3

        _wait_until(three_stored, 60, "3 records from the run")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == -signal.SIGKILL

    # The killed run's workers notice that their parent died and kill their own groups.
    worker_pids = [int(p.read_text()) for p in pid_dir.glob("*.pid")]
    assert worker_pids
    _wait_until(lambda: not any(pid_alive(p) for p in worker_pids), 10,
                "the killed run's workers to exit")

    raw = store.read_bytes()
    before = read_records(store)
    k = len(before)
    assert 3 <= k < 20
    with ResultStore(store) as s:  # opening drops a torn tail, if the kill left one
        assert len(s) == k
    raw_after = store.read_bytes()
    assert raw.startswith(raw_after) and (raw_after == b"" or raw_after.endswith(b"\n"))
    assert len(raw_after.splitlines()) == k  # k complete lines, nothing else
    assert all(r["status"] == "ok" for r in before)

    subprocess.run(cmd, check=True, timeout=120, env=env)
    after = read_records(store)
    assert after[:k] == before  # nothing lost or rewritten
    assert sorted(r["key"] for r in after) == sorted(f"kill/seed={i}" for i in range(20))
    assert len(store.read_bytes().splitlines()) == 20
    assert all(r["status"] == "ok" and r["result"]["i"] == r["kwargs"]["i"] for r in after)
    assert not list(tmp.iterdir())  # folders the kill left behind were swept by the resume


def test_jobs_of_a_sigkilled_run_do_not_outlive_it(tmp_path):
    pid_dir, tmp = tmp_path / "pids", tmp_path / "tmp"
    pid_dir.mkdir()
    tmp.mkdir()
    cmd = [sys.executable, str(HERE / "runner_kill_script.py"), str(tmp_path / "r.jsonl"),
           str(pid_dir), "hang"]
    proc = subprocess.Popen(cmd, start_new_session=True, env={**os.environ, "TMPDIR": str(tmp)})
    try:
        _wait_until(lambda: (pid_dir / "worker.pid").exists(), 60, "the hanging job to start")
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    try:
        pids = [int((pid_dir / f"{n}.pid").read_text()) for n in ("worker", "grandchild")]
        _wait_until(lambda: not any(pid_alive(p) for p in pids), 10,
                    f"the orphaned job's processes {pids} to exit")
    finally:
        kill_leftovers(pid_dir)
    _wait_until(lambda: not list(tmp.iterdir()), 10, "the orphaned job's folder to go")
    assert read_records(tmp_path / "r.jsonl") == []


def test_sweep_removes_only_folders_of_dead_launchers(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f"ftamp-job-{dead.pid}-abc"
    mine = tmp_path / f"ftamp-job-{os.getpid()}-abc"
    other = tmp_path / "ftamp-job-notapid"
    for d in (stale, mine, other):
        d.mkdir()
        (d / "job.json").write_text("{}")
    assert sweep_stale_job_dirs(str(tmp_path)) == 1
    assert not stale.exists() and mine.exists() and other.exists()
