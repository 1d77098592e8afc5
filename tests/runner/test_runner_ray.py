"""RayExecutor against a private local Ray instance on 127.0.0.1: same records as LocalPool."""

from __future__ import annotations

import pytest

from ftamp.errors import InputError
from ftamp.runner import Job, LocalPool, RayExecutor, read_records, run_jobs, strip_timing
from runner_test_helpers import HERE

MOD = "runner_jobs_for_tests"


def _jobs() -> list[Job]:
    return [
        Job("ray/sq=1", f"{MOD}:square", {"x": 1}),
        Job("ray/sq=2", f"{MOD}:square", {"x": 2}),
        Job("ray/sq=3", f"{MOD}:square", {"x": 3}),
        Job("ray/fail", f"{MOD}:fail", {"message": "ray boom"}),
        Job("ray/timeout", f"{MOD}:sleep_job", {"i": 9, "seconds": 60}, timeout_s=1.0),
    ]


def test_ray_executor_validates_its_arguments():
    with pytest.raises(InputError, match="address"):
        RayExecutor(address="")
    with pytest.raises(InputError, match="num_cpus"):
        RayExecutor(address=None, num_cpus=0)
    with pytest.raises(InputError, match="max_in_flight"):
        RayExecutor(max_in_flight=0)


def test_ray_executor_gives_the_same_records_as_local_pool(tmp_path):
    ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'ftamp[ray]')")
    assert not ray.is_initialized()
    progress = []
    ray_exec = RayExecutor(address=None, num_cpus=2, timeout_s=60, pythonpath=[HERE],
                           max_in_flight=3, init_kwargs={"log_to_driver": False})
    s_ray = run_jobs(_jobs(), tmp_path / "ray.jsonl", ray_exec,
                     progress=lambda d, t, r: progress.append((d, t)))
    assert not ray.is_initialized()  # the private instance was shut down
    s_loc = run_jobs(_jobs(), tmp_path / "local.jsonl",
                     LocalPool(workers=2, timeout_s=60, pythonpath=[HERE]))
    assert (s_ray.ok, s_ray.error, s_ray.timeout) == (s_loc.ok, s_loc.error, s_loc.timeout) \
        == (3, 1, 1)
    assert progress == [(i, 5) for i in range(1, 6)]

    def by_key(path):
        return {r["key"]: strip_timing(r) for r in read_records(path)}

    ray_recs, loc_recs = by_key(tmp_path / "ray.jsonl"), by_key(tmp_path / "local.jsonl")
    assert ray_recs == loc_recs
    assert ray_recs["ray/sq=3"]["result"] == {"x": 3, "square": 9}
    assert "ValueError: ray boom" in ray_recs["ray/fail"]["error"]
    assert ray_recs["ray/timeout"]["status"] == "timeout"
