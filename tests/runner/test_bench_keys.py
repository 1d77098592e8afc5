"""``ftamp bench`` and its harness: the run settings are part of a job's key (a rerun with another
time limit or without trajectories runs again instead of reporting the old records), stores
written with the keys of before keep their records, and bad input (a time limit that is not
positive, ``--seeds`` < 1, a malformed problem file, ``--ray`` without a cluster) is exit 2
before anything runs: no job, no error record, not even a store file.

The solves themselves are not what these tests are about: a fake executor stands in for the
local pool and answers each job at once (a record the way the pool writes it).
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

import ftamp.runner as runner
from ftamp.benchmarks import harness
from ftamp.cli import EXIT_BAD_INPUT, EXIT_SOLVED, main
from ftamp.errors import InputError
from ftamp.runner import Executor, ResultStore, make_record, read_records

PROBLEM, SOLVER = "pick_place", "single_plan"


class FakePool(Executor):
    """Answers every job at once with an ``ok`` record whose result echoes its settings."""

    calls: list[list[str]] = []

    def __init__(self, workers=None, **kw):
        pass

    def execute(self, jobs, on_result):
        FakePool.calls.append([j.key for j in jobs])
        for j in jobs:
            kw = j.kwargs
            res = {"problem": kw["problem"], "solver": kw["solver"], "seed": kw["seed"],
                   "status": "solved", "solved": True, "validated": True, "violations": [],
                   "time_s": kw["time_limit"] / 10, "wall_s": 1.0, "plan_length": 2,
                   "plan": ["a", "b"], "nlp_count": 3, "trajectory": kw["trajectory"]}
            on_result(make_record(j, status="ok", result=res, timeout_s=j.timeout_s,
                                  started_at="2026-01-01T00:00:00+00:00",
                                  finished_at="2026-01-01T00:00:01+00:00", wall_s=1.0))


@pytest.fixture
def fake_pool(monkeypatch):
    FakePool.calls = []
    monkeypatch.setattr(runner, "LocalPool", FakePool)
    return FakePool


def _bench(store: Path, *extra: str) -> list[str]:
    return ["bench", "--problems", PROBLEM, "--solvers", SOLVER, "--seeds", "1",
            "--store", str(store), "-q", *extra]


# ---------------------------------------------------------------------------------------------
# the key

def test_the_key_names_time_limit_and_trajectory():
    def key(**kw):
        (job,) = harness.make_jobs([PROBLEM], [SOLVER], [3], **kw)
        return job.key

    assert key(time_limit=100) == "pick_place/single_plan/time_limit=100/seed=3"
    assert key(time_limit=50) == "pick_place/single_plan/time_limit=50/seed=3"
    assert key(time_limit=0.5, trajectory=False) == \
        "pick_place/single_plan/time_limit=0.5+no_trajectory/seed=3"
    assert key(time_limit=100, options={"b": 2, "a": "x"}, nlp_workers=2) == \
        "pick_place/single_plan+a=x+b=2+nlp_workers=2/time_limit=100/seed=3"
    assert harness.job_key(PROBLEM, SOLVER, 3, 12.25, True) == \
        "pick_place/single_plan/time_limit=12.25/seed=3"
    # the key of before, for the records of stores written then
    (job,) = harness.make_jobs([PROBLEM], [SOLVER], [3], 100)
    assert harness.legacy_job_key(job.kwargs) == "pick_place/single_plan/seed=3"


@pytest.mark.parametrize("bad", [0, -1, float("nan"), float("inf"), "100", True])
def test_make_jobs_refuses_a_bad_time_limit(bad):
    with pytest.raises(InputError, match="time limit") as info:
        harness.make_jobs([PROBLEM], [SOLVER], [0], bad)
    assert info.value.field == "time_limit"


def test_make_jobs_refuses_bad_seeds():
    for bad in (-1, 1.5, True):
        with pytest.raises(InputError, match="seeds") as info:
            harness.make_jobs([PROBLEM], [SOLVER], [0, bad], 10)
        assert info.value.field == "seeds"


def test_a_rerun_with_other_settings_runs_again(tmp_path, fake_pool):
    store = tmp_path / "results.jsonl"

    def run(time_limit, trajectory=True):
        return harness.run_benchmark([PROBLEM], [SOLVER], [0], time_limit, store,
                                     trajectory=trajectory)

    (r100,) = run(100)
    (r50,) = run(50)
    (r50_nt,) = run(50, trajectory=False)
    assert len(fake_pool.calls) == 3 and all(len(c) == 1 for c in fake_pool.calls)
    assert (r100["kwargs"]["time_limit"], r50["kwargs"]["time_limit"]) == (100, 50)
    assert r100["result"]["time_s"] == 10.0 and r50["result"]["time_s"] == 5.0
    assert r50_nt["kwargs"]["trajectory"] is False and r50_nt["result"]["trajectory"] is False
    # the same settings again: resumed from the store, nothing runs
    (again,) = run(50)
    assert len(fake_pool.calls) == 4 and fake_pool.calls[-1] == []
    assert again == r50
    assert len(read_records(store)) == 3


def test_the_cli_rerun_with_another_time_limit_or_no_trajectory_runs_again(tmp_path, capsys,
                                                                            fake_pool):
    store = tmp_path / "results.jsonl"
    assert main(_bench(store, "--time-limit", "100")) == EXIT_SOLVED
    assert main(_bench(store, "--time-limit", "40")) == EXIT_SOLVED
    assert main(_bench(store, "--time-limit", "40", "--no-trajectory")) == EXIT_SOLVED
    assert main(_bench(store, "--time-limit", "40", "--no-trajectory")) == EXIT_SOLVED
    capsys.readouterr()
    assert [len(c) for c in fake_pool.calls] == [1, 1, 1, 0]
    recs = read_records(store)
    assert sorted((r["kwargs"]["time_limit"], r["kwargs"]["trajectory"]) for r in recs) == \
        [(40, False), (40, True), (100, True)]


def _legacy_store(path: Path, time_limit=100.0, trajectory=True) -> dict:
    """A store as ftamp wrote it before the settings were in the key."""
    (job,) = harness.make_jobs([PROBLEM], [SOLVER], [0], time_limit, trajectory)
    rec = {"key": harness.legacy_job_key(job.kwargs), "fn": job.fn, "kwargs": job.kwargs,
           "status": "ok",
           "result": {"problem": PROBLEM, "solver": SOLVER, "seed": 0, "status": "solved",
                      "solved": True, "validated": True, "violations": [], "time_s": 1.25,
                      "wall_s": 2.0, "plan_length": 2, "plan": ["a", "b"], "nlp_count": 7},
           "error": None, "timeout_s": job.timeout_s, "started_at": "2025-01-01T00:00:00+00:00",
           "finished_at": "2025-01-01T00:00:02+00:00", "wall_s": 2.0}
    assert rec["key"] == "pick_place/single_plan/seed=0"
    with ResultStore(path) as st:
        st.append(rec)
    return rec


def test_a_store_written_before_keeps_its_records(tmp_path, fake_pool):
    store = tmp_path / "old.jsonl"
    old = _legacy_store(store, time_limit=100.0)
    # same settings: the old record stands for the job, with its key; nothing runs
    (rec,) = harness.run_benchmark([PROBLEM], [SOLVER], [0], 100.0, store)
    assert fake_pool.calls == [[]]
    assert rec == old and rec["key"] == "pick_place/single_plan/seed=0"
    # another time limit: it runs, under the new key; the old record stays as it was
    (rec,) = harness.run_benchmark([PROBLEM], [SOLVER], [0], 30.0, store)
    assert fake_pool.calls[-1] == ["pick_place/single_plan/time_limit=30/seed=0"]
    assert rec["key"] == "pick_place/single_plan/time_limit=30/seed=0"
    recs = read_records(store)
    assert [r["key"] for r in recs] == ["pick_place/single_plan/seed=0",
                                        "pick_place/single_plan/time_limit=30/seed=0"]
    assert recs[0] == old
    # and the summary of the old store reads as before
    assert harness.summarize([old])[(PROBLEM, SOLVER)]["time_mean"] == 1.25


def test_an_old_record_without_trajectories_is_not_taken_for_a_run_with_them(tmp_path,
                                                                            fake_pool):
    store = tmp_path / "old.jsonl"
    _legacy_store(store, time_limit=100.0, trajectory=False)
    (rec,) = harness.run_benchmark([PROBLEM], [SOLVER], [0], 100.0, store, trajectory=True)
    assert len(fake_pool.calls[-1]) == 1 and rec["kwargs"]["trajectory"] is True


# ---------------------------------------------------------------------------------------------
# bad input: exit 2 before anything runs, no store file

def _bad_input(capsys, store: Path, argv: list[str], *expect: str) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT, err
    for e in expect:
        assert e in err, err
    assert "Traceback" not in err
    assert not store.exists(), "the store file was created"
    assert not store.parent.exists() or not any(store.parent.iterdir())
    return err


@pytest.mark.parametrize("limit", ["-5", "0", "nan"])
def test_a_time_limit_that_is_not_positive_is_bad_input(tmp_path, capsys, fake_pool, limit):
    store = tmp_path / "bench" / "results.jsonl"
    _bad_input(capsys, store, _bench(store, "--time-limit", limit), "--time-limit")
    assert fake_pool.calls == []


def test_first_seed_adds_seeds_to_a_store(tmp_path, capsys, fake_pool):
    """``--first-seed K --seeds N`` runs seeds K..K+N-1 under the same keys as ``--seeds``, so
    that a table is extended (or split over machines) without running a seed twice."""
    store = tmp_path / "bench" / "results.jsonl"
    assert main(_bench(store, "--first-seed", "2")) == EXIT_SOLVED
    assert fake_pool.calls[-1] == ["pick_place/single_plan/time_limit=100/seed=2"]
    argv = _bench(store)
    argv[argv.index("--seeds") + 1] = "3"
    assert main(argv) == EXIT_SOLVED                     # seeds 0..2: seed 2 is in the store
    assert sorted(fake_pool.calls[-1]) == ["pick_place/single_plan/time_limit=100/seed=0",
                                           "pick_place/single_plan/time_limit=100/seed=1"]
    capsys.readouterr()
    _bad_input(capsys, tmp_path / "other" / "r.jsonl",
               _bench(tmp_path / "other" / "r.jsonl", "--first-seed", "-1"), "--first-seed", "-1")


@pytest.mark.parametrize("seeds", ["0", "-2"])
def test_seeds_below_one_are_bad_input(tmp_path, capsys, fake_pool, seeds):
    store = tmp_path / "bench" / "results.jsonl"
    argv = _bench(store)
    argv[argv.index("--seeds") + 1] = seeds
    _bad_input(capsys, store, argv, "--seeds", seeds)
    assert fake_pool.calls == []


def test_a_malformed_problem_file_is_bad_input(tmp_path, capsys, fake_pool):
    bad = tmp_path / "broken.yaml"
    bad.write_text("format: ftamp-problem/1\nname: broken\nrobots: 3\n")
    store = tmp_path / "bench" / "results.jsonl"
    argv = _bench(store)
    argv[argv.index("--problems") + 1] = f"{PROBLEM},{bad}"
    _bad_input(capsys, store, argv, str(bad))
    assert fake_pool.calls == []


def test_a_missing_problem_file_and_an_unknown_name_are_bad_input(tmp_path, capsys, fake_pool):
    store = tmp_path / "bench" / "results.jsonl"
    for p in (str(tmp_path / "missing.yaml"), "no_such_problem"):
        argv = _bench(store)
        argv[argv.index("--problems") + 1] = p
        _bad_input(capsys, store, argv, p)
    assert fake_pool.calls == []


# ---------------------------------------------------------------------------------------------
# --ray with no cluster: exit 2 with what to do, not a traceback; nothing started

def _gcs_running() -> bool:
    for d in os.listdir("/proc") if os.path.isdir("/proc") else []:
        try:
            with open(f"/proc/{d}/comm") as f:
                if f.read().strip().startswith("gcs_server"):
                    return True
        except OSError:
            continue
    return False


def _bench_subprocess(tmp_path: Path, ray: str) -> tuple[subprocess.CompletedProcess, Path]:
    pytest.importorskip("ray", reason="ray is not installed (pip install 'ftamp[ray]')")
    store = tmp_path / "bench" / "results.jsonl"
    env = {k: v for k, v in os.environ.items() if k != "RAY_ADDRESS"}
    # ray looks for the cluster of the last `ray start` in RAY_TMPDIR: an empty folder here
    env.update(TMPDIR=str(tmp_path), RAY_TMPDIR=str(tmp_path), OPENBLAS_NUM_THREADS="1")
    cp = subprocess.run([sys.executable, "-m", "ftamp.cli", *_bench(store, "--ray", ray)],
                        env=env, cwd=tmp_path, capture_output=True, text=True, timeout=180,
                        stdin=subprocess.DEVNULL)
    return cp, store


def _check_no_cluster(cp, store, where: str) -> None:
    assert cp.returncode == EXIT_BAD_INPUT, cp.stderr[-3000:]
    assert f"no Ray cluster at {where}" in cp.stderr, cp.stderr
    assert "start one with `ray start --head` or use --ray local" in cp.stderr
    assert "--ray" in cp.stderr and "Traceback" not in cp.stderr
    assert not store.exists() and not store.parent.exists()


def test_ray_auto_without_a_cluster_is_bad_input(tmp_path):
    if _gcs_running():
        pytest.skip("a Ray cluster runs on this machine (another test?): 'auto' would find it")
    cp, store = _bench_subprocess(tmp_path, "auto")
    _check_no_cluster(cp, store, "auto")
    assert not _gcs_running(), "a Ray cluster was started"


def test_ray_at_an_address_where_none_listens_is_bad_input(tmp_path):
    with socket.socket() as s:   # a port of 127.0.0.1 that nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cp, store = _bench_subprocess(tmp_path, f"127.0.0.1:{port}")
    _check_no_cluster(cp, store, f"127.0.0.1:{port}")


def test_find_ray_cluster_says_where_it_looked(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(InputError, match=f"no Ray cluster at 127.0.0.1:{port}"):
        runner.find_ray_cluster(f"127.0.0.1:{port}", timeout_s=1.0)
    with pytest.raises(InputError, match="host:port"):
        runner.find_ray_cluster("not an address")
