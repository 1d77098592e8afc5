"""Job model and ResultStore: validation, append-only writes, duplicates, torn lines, locking."""

from __future__ import annotations

import json

import pytest

from ftamp.errors import InputError, UnknownNameError
from ftamp.runner import Job, ResultStore, make_record, read_records, resolve_fn, strip_timing


def _rec(key: str, value: int = 0) -> dict:
    return {"key": key, "status": "ok", "result": value}


# -- Job ----------------------------------------------------------------------------------------

def test_job_kwargs_are_frozen_as_their_json_round_trip():
    kwargs = {"seed": 3, "pose": (1.0, 2.0)}
    job = Job("lab_1/fnpp_trng/seed=3", "pkg.mod:fn", kwargs)
    kwargs["seed"] = 99
    assert job.kwargs == {"seed": 3, "pose": [1.0, 2.0]}
    assert Job.from_dict(job.to_dict()) == job
    assert "lab_1/fnpp_trng/seed=3" in repr(job)
    assert len({job, Job.from_dict(job.to_dict()), Job("other", "pkg.mod:fn", {})}) == 2


@pytest.mark.parametrize("fn", ["nofunction", "a:b:c", ":f", "mod:", "1mod:f", "mod:f-g", 3])
def test_job_rejects_malformed_fn(fn):
    with pytest.raises(InputError, match="fn"):
        Job("k", fn, {})


def test_job_rejects_bad_key_kwargs_and_timeout():
    with pytest.raises(InputError, match="key"):
        Job("", "m:f", {})
    with pytest.raises(InputError, match="JSON"):
        Job("k", "m:f", {"x": object()})
    with pytest.raises(InputError, match="string keys"):
        Job("k", "m:f", {1: 2})
    for bad in (0, -1.0, float("inf"), True, "10"):
        with pytest.raises(InputError, match="timeout_s"):
            Job("k", "m:f", {}, timeout_s=bad)


def test_job_is_frozen():
    job = Job("k", "m:f", {})
    with pytest.raises(AttributeError, match="cannot assign to field 'key'"):
        job.key = "other"  # type: ignore[misc]


def test_resolve_fn():
    assert resolve_fn("json:dumps") is json.dumps
    assert resolve_fn("json:JSONEncoder.encode") is json.JSONEncoder.encode
    with pytest.raises(UnknownNameError, match="cannot import"):
        resolve_fn("no_such_module_xyz:f")
    with pytest.raises(UnknownNameError, match="no attribute"):
        resolve_fn("json:no_such_fn")


def test_make_record_and_strip_timing():
    job = Job("k", "m:f", {"a": 1})
    rec = make_record(job, status="ok", result=[1], started_at="t0", finished_at="t1", wall_s=2)
    assert strip_timing(rec) == {"key": "k", "fn": "m:f", "kwargs": {"a": 1}, "status": "ok",
                                 "result": [1], "error": None, "timeout_s": None}
    with pytest.raises(InputError, match="status"):
        make_record(job, status="done", started_at="", finished_at="", wall_s=0)


# -- ResultStore ----------------------------------------------------------------------------------

def test_store_appends_and_reopens(tmp_path):
    path = tmp_path / "sub" / "results.jsonl"
    with ResultStore(path) as store:
        assert len(store) == 0
        assert store.append(_rec("a", 1))
        assert store.append(_rec("b", 2))
        assert store.done_keys() == {"a", "b"}
        assert "a" in store and "c" not in store
    lines = path.read_bytes().split(b"\n")
    assert lines[-1] == b"" and len(lines) == 3
    with ResultStore(path) as store:
        assert [r["key"] for r in store.records()] == ["a", "b"]
        assert store.get("b")["result"] == 2
        assert store.get("zzz") is None
        store.append(_rec("c", 3))
    assert [r["key"] for r in read_records(path)] == ["a", "b", "c"]


def test_store_never_writes_a_key_twice(tmp_path):
    path = tmp_path / "r.jsonl"
    with ResultStore(path) as store:
        assert store.append(_rec("a", 1))
        assert not store.append(_rec("a", 2))
    with ResultStore(path) as store:
        assert not store.append(_rec("a", 3))
        assert store.get("a")["result"] == 1
    assert len(path.read_bytes().splitlines()) == 1


def test_store_records_are_copies(tmp_path):
    with ResultStore(tmp_path / "r.jsonl") as store:
        store.append({"key": "a", "result": {"x": 1}})
        store.records()[0]["result"]["x"] = 2
        assert store.get("a")["result"] == {"x": 1}


@pytest.mark.parametrize("torn", [b'{"key": "c", "stat', b'{"key": "c"', b"\x00\x00\x00",
                                  b'{"key": "c", "sta\n', b"\xff\xfe\n"])
def test_store_drops_and_truncates_a_torn_last_line(tmp_path, torn):
    path = tmp_path / "r.jsonl"
    with ResultStore(path) as store:
        store.append(_rec("a"))
        store.append(_rec("b"))
    good = path.read_bytes()
    path.write_bytes(good + torn)
    with ResultStore(path) as store:
        assert store.done_keys() == {"a", "b"}
        assert path.read_bytes() == good  # truncated back to the last complete record
        store.append(_rec("c"))
    assert [r["key"] for r in read_records(path)] == ["a", "b", "c"]


def test_read_records_skips_a_torn_line_without_touching_the_file(tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_bytes(b'{"key": "a"}\n{"key": "b"')
    assert [r["key"] for r in read_records(path)] == ["a"]
    assert path.read_bytes() == b'{"key": "a"}\n{"key": "b"'


def test_store_rejects_corruption_before_the_last_line(tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_bytes(b'{"key": "a"}\nnot json\n{"key": "b"}\n')
    with pytest.raises(InputError, match="line 2"):
        ResultStore(path)
    with pytest.raises(InputError, match="line 2"):
        read_records(path)
    path.write_bytes(b'{"key": "a"}\n[1, 2]\n{"key": "b"}\n')
    with pytest.raises(InputError, match="line 2"):
        ResultStore(path)


def test_store_has_a_single_writer(tmp_path):
    path = tmp_path / "r.jsonl"
    with ResultStore(path):
        with pytest.raises(InputError, match="single writer"):
            ResultStore(path)
    with ResultStore(path) as again:  # the lock is released on close
        assert len(again) == 0


def test_store_rejects_bad_records_and_closed_use(tmp_path):
    store = ResultStore(tmp_path / "r.jsonl")
    with pytest.raises(InputError, match="key"):
        store.append({"status": "ok"})
    with pytest.raises(InputError, match="key"):
        store.append({"key": ""})
    with pytest.raises(InputError, match="JSON"):
        store.append({"key": "a", "result": object()})
    assert len(store) == 0 and (tmp_path / "r.jsonl").read_bytes() == b""
    store.close()
    assert store.closed and "closed" in repr(store)
    with pytest.raises(InputError, match="closed"):
        store.append(_rec("a"))
    with pytest.raises(InputError, match="not a file"):
        ResultStore(tmp_path)
