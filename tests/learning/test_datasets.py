"""ftamp.learning.datasets: deterministic, resumable, extensible generation through the runner;
rejections, failed chunks, mismatched folders; the dataset reader and the CLI's dataset/train."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ftamp.errors import InputError, UnknownNameError
from ftamp.learning import registry
from ftamp.learning.datasets import (GenerationError, generate, item_seed, open_dataset,
                                     read_manifest)
from ftamp.runner import LocalPool, read_records
from learning_gens_for_tests import BAD_ITEM, FAILS_ONCE, HERE, NEVER, TINY, TINY2

PYPATH = [str(HERE)]


def _pool(workers: int = 2) -> LocalPool:
    return LocalPool(workers=workers, timeout_s=120, pythonpath=PYPATH)


def _gen(spec, n, out, **kw):
    kw.setdefault("chunk", 4)
    return generate(spec, n, out, executor=kw.pop("executor", _pool()), **kw)


def _content(out: Path) -> list[tuple[int, dict]]:
    return [(i, {k: v.tolist() for k, v in a.items()}) for i, a in open_dataset(out)]


def _shard_hashes(out: Path) -> list[str]:
    return [s["sha256"] for s in read_manifest(out).shards]


def test_item_seed_is_deterministic_and_distinct():
    assert item_seed(0, 5) == item_seed(0, 5)
    seeds = {item_seed(s, i) for s in range(3) for i in range(50)}
    assert len(seeds) == 150


def test_same_seed_same_shards_and_items(tmp_path):
    a = _gen(TINY, 10, tmp_path / "a", seed=3)
    b = _gen(TINY, 10, tmp_path / "b", seed=3, executor=_pool(workers=1))
    assert a.items == b.items == 10 and a.complete
    assert _shard_hashes(tmp_path / "a") == _shard_hashes(tmp_path / "b")
    for sh in a.shards:  # byte-identical files
        assert (tmp_path / "a" / sh["file"]).read_bytes() == (tmp_path / "b" / sh["file"]).read_bytes()
    items = _content(tmp_path / "a")
    assert [i for i, _ in items] == list(range(10))
    assert [np.asarray(x["x"]).shape for _, x in items][:3] == [(1, 3), (2, 3), (3, 3)]
    other = _gen(TINY, 10, tmp_path / "c", seed=4)
    assert _shard_hashes(tmp_path / "c") != _shard_hashes(tmp_path / "a")
    assert other.seed == 4


def test_manifest_fields(tmp_path):
    m = _gen(TINY, 5, tmp_path / "d", seed=1, params={"width": 2})
    data = json.loads((tmp_path / "d" / "manifest.json").read_text())
    assert data["format"] == "ftamp-dataset" and data["version"] == 1
    assert (data["dataset"], data["generator"], data["signature"]) == (
        "tiny", "learning_gens_for_tests:tiny", "tiny/v1")
    assert data["params"] == {"width": 2, "reject_every": 0, "sleep_s": 0.0}
    assert data["seed"] == 1 and data["n"] == 5 and data["items"] == 5 and data["complete"]
    assert data["code"]["ftamp"] and "git" in data["code"] and data["created"]
    for sh in data["shards"]:
        assert len(sh["sha256"]) == 64 and sh["indices"] and sh["rejected"] == []
    assert m.items == 5


def test_rejections_are_skipped_and_recorded(tmp_path):
    m = _gen(TINY, 10, tmp_path / "r", params={"reject_every": 3})
    idx = [i for i, _ in open_dataset(tmp_path / "r")]
    assert len(idx) == 10 and all(i % 3 != 1 for i in idx)
    assert idx == [i for i in range(max(idx) + 1) if i % 3 != 1]
    rejected = [r for s in m.shards for r in s["rejected"]]
    assert m.rejected == len(rejected) > 0 and all(r % 3 == 1 for r in rejected)


def test_a_killed_store_resumes_without_duplicates(tmp_path):
    ref = tmp_path / "ref"
    _gen(TINY, 12, ref, params={"reject_every": 4})
    part = tmp_path / "part"
    shutil.copytree(ref, part)
    # the run was killed: the last chunk's record is gone, its shard half-written, a torn line
    lines = (part / "jobs.jsonl").read_text().splitlines(keepends=True)
    last = json.loads(lines[-1])
    (part / "jobs.jsonl").write_text("".join(lines[:-1]) + '{"key": "chunk=0000')
    (part / last["result"]["file"]).unlink()
    (part / "shards" / ".000003.npz.tmp-dead").write_bytes(b"partial")
    (part / "manifest.json").unlink()
    _gen(TINY, 12, part, params={"reject_every": 4})
    keys = [r["key"] for r in read_records(part / "jobs.jsonl")]
    assert len(keys) == len(set(keys))
    assert _content(part) == _content(ref)
    assert _shard_hashes(part) == _shard_hashes(ref)


def test_sigkilled_generation_continues_where_it_stopped(tmp_path):
    out = tmp_path / "killed"
    script = (f"import sys; sys.path.insert(0, {str(HERE)!r})\n"
              "from learning_gens_for_tests import TINY\n"
              "from ftamp.learning.datasets import generate\n"
              "from ftamp.runner import LocalPool\n"
              f"generate(TINY, 12, {str(out)!r}, chunk=2, params={{'sleep_s': 0.15}},\n"
              f"         executor=LocalPool(workers=1, pythonpath=[{str(HERE)!r}]))\n")
    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True)
    store = out / "jobs.jsonl"
    deadline = time.monotonic() + 60
    while not (store.exists() and len(store.read_text().splitlines()) >= 2):
        assert proc.poll() is None, "the generation ended before it could be killed"
        assert time.monotonic() < deadline, "no chunk finished within 60 s"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = len(read_records(store))
    assert 2 <= done_before < 6
    m = _gen(TINY, 12, out, chunk=2, params={"sleep_s": 0.15})
    recs = read_records(store)
    assert len(recs) == len({r["key"] for r in recs}) == 6   # only the missing chunks ran
    ref = _gen(TINY, 12, tmp_path / "ref", chunk=12, params={"sleep_s": 0.0})
    # neither sleep_s nor the chunk size changes the items: same content as one uninterrupted run
    assert _content(out) == _content(tmp_path / "ref") and m.items == ref.items == 12


def test_a_larger_n_extends_the_folder(tmp_path):
    _gen(TINY, 6, tmp_path / "e", params={"reject_every": 5})
    before = read_records(tmp_path / "e" / "jobs.jsonl")
    m = _gen(TINY, 14, tmp_path / "e", params={"reject_every": 5})
    after = read_records(tmp_path / "e" / "jobs.jsonl")
    assert [r["key"] for r in after[:len(before)]] == [r["key"] for r in before]
    _gen(TINY, 14, tmp_path / "one", params={"reject_every": 5}, chunk=20)
    assert m.items == 14 and _content(tmp_path / "e") == _content(tmp_path / "one")
    # a smaller n reads the first items of the same folder, running nothing
    m6 = _gen(TINY, 6, tmp_path / "e", params={"reject_every": 5})
    assert m6.items == 6 and len(read_records(tmp_path / "e" / "jobs.jsonl")) == len(after)
    assert _content(tmp_path / "e") == _content(tmp_path / "one")[:6]


@pytest.mark.parametrize("change, field, old, new", [
    ({"seed": 2}, "seed", "1", "2"),
    ({"params": {"width": 5}}, "params", "'width': 3", "'width': 5"),
    ({"chunk": 3}, "chunk", "4", "3"),
    ({"spec": TINY2}, "dataset", "'tiny'", "'tiny2'"),
])
def test_resuming_with_another_config_names_both_values(tmp_path, change, field, old, new):
    _gen(TINY, 4, tmp_path / "m", seed=1)
    kw = {"seed": 1, **change}
    spec = kw.pop("spec", TINY)
    with pytest.raises(InputError) as exc:
        _gen(spec, 4, tmp_path / "m", **kw)
    assert exc.value.field == field and old in str(exc.value) and new in str(exc.value)


def test_the_store_alone_also_guards_the_config(tmp_path):
    _gen(TINY, 4, tmp_path / "s", seed=1)
    (tmp_path / "s" / "manifest.json").unlink()
    with pytest.raises(InputError, match="seed"):
        _gen(TINY, 4, tmp_path / "s", seed=7)


def test_bad_arguments(tmp_path):
    with pytest.raises(InputError, match="unknown parameter"):
        _gen(TINY, 4, tmp_path / "x", params={"colour": 1})
    with pytest.raises(InputError, match="positive"):
        _gen(TINY, 0, tmp_path / "x")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not empty"):
        _gen(TINY, 4, tmp_path / "full")
    with pytest.raises(UnknownNameError, match="unknown dataset"):
        generate("no_such_dataset", 4, tmp_path / "y")
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_a_failed_chunk_is_an_error_and_is_retried_by_the_next_call(tmp_path):
    flags = tmp_path / "flags"
    flags.mkdir()
    out = tmp_path / "f"
    with pytest.raises(GenerationError, match="generator failure at index 5"):
        _gen(FAILS_ONCE, 8, out, params={"flag_dir": str(flags)})
    m = read_manifest(out)
    assert m.items == 4 and not m.complete           # chunk 0 kept, chunk 1 failed
    (flags / "allow").write_text("")
    m = _gen(FAILS_ONCE, 8, out, params={"flag_dir": str(flags)})
    keys = [r["key"] for r in read_records(out / "jobs.jsonl")]
    assert m.complete and "chunk=000001/try=1" in keys and len(open_dataset(out)) == 8


def test_all_rejected_and_bad_items_stop_with_a_message(tmp_path):
    with pytest.raises(GenerationError, match="numeric"):
        _gen(BAD_ITEM, 2, tmp_path / "b")
    with pytest.raises(GenerationError, match="only 0 of 2 items after 8 indices"):
        _gen(NEVER, 2, tmp_path / "n", max_draws=8)
    assert read_manifest(tmp_path / "n").rejected == 8


def test_reading_checks_signature_and_hashes(tmp_path):
    _gen(TINY, 6, tmp_path / "h")
    with pytest.raises(InputError) as exc:
        open_dataset(tmp_path / "h", expect="other/v2")
    assert "'tiny/v1'" in str(exc.value) and "'other/v2'" in str(exc.value)
    data = open_dataset(tmp_path / "h", expect=("other/v2", "tiny/v1"))
    data.verify()
    ref = data.ref()
    assert ref["signature"] == "tiny/v1" and ref["items"] == 6 and len(ref["content_hash"]) == 64
    assert data.stack("index").shape == (6, 1)
    with pytest.raises(InputError, match="differs"):
        data.stack("x")
    shard = tmp_path / "h" / read_manifest(tmp_path / "h").shards[1]["file"]
    shard.write_bytes(shard.read_bytes()[:-3] + b"xyz")
    with pytest.raises(InputError, match="does not match the manifest"):
        open_dataset(tmp_path / "h").verify()
    with pytest.raises(InputError, match="does not match the manifest"):
        list(open_dataset(tmp_path / "h"))
    with pytest.raises(InputError, match="no manifest"):
        open_dataset(tmp_path)


# ------------------------------------------------------------------------------------------------
# the CLI

@pytest.fixture
def tiny_registered(monkeypatch):
    """TINY, TINY2 and a test model in the registry; the workers find the test module."""
    monkeypatch.setitem(registry.DATASETS, "tiny", TINY)
    monkeypatch.setitem(registry.DATASETS, "tiny2", TINY2)
    monkeypatch.setitem(registry.MODELS, "mean", registry.ModelSpec(
        "mean", "learning_gens_for_tests:mean_trainer", "mean of the rows", ("tiny",)))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))


def test_cli_dataset_and_train(tmp_path, tiny_registered, capsys):
    from ftamp.cli import main
    from ftamp.learning.modelfile import load_model

    out = tmp_path / "cli"
    assert main(["dataset", "tiny", "--n", "5", "--out", str(out), "--workers", "2",
                 "--chunk", "2", "--param", "width=4", "--seed", "2"]) == 0
    cap = capsys.readouterr()
    assert "5/5 items" in cap.err and "items/s" in cap.err and "5 items of tiny" in cap.out
    assert read_manifest(out).params["width"] == 4
    assert main(["dataset", "--list"]) == 0
    assert "tiny" in capsys.readouterr().out
    # resuming with another seed, an unknown parameter, an unknown name: exit 2, nothing written
    for argv, msg in ((["--seed", "3"], "seed"), (["--param", "depth=1"], "unknown parameter"),
                      (["--n", "0"], "--n")):
        assert main(["dataset", "tiny", "--n", "5", "--out", str(out), "--param", "width=4",
                     "--seed", "2"] + argv) == 2
        assert msg in capsys.readouterr().err
    assert main(["dataset", "nope", "--n", "1", "--out", str(tmp_path / "nope")]) == 2
    assert not (tmp_path / "nope").exists()

    model = tmp_path / "models" / "mean.npz"
    assert main(["train", "mean", "--data", str(out), "--out", str(model), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    man, state = load_model(model, expect_model="mean", expect_signature="tiny/v1")
    assert res["metrics"] == man["metrics"] and state["mean"].shape == (4,)
    assert man["dataset"]["content_hash"] == open_dataset(out).content_hash

    other = tmp_path / "other"
    assert main(["dataset", "tiny2", "--n", "2", "--out", str(other)]) == 0
    capsys.readouterr()
    assert main(["train", "mean", "--data", str(other), "--out", str(tmp_path / "m2.npz")]) == 2
    err = capsys.readouterr().err
    assert "'tiny2/v1'" in err and "'tiny/v1'" in err and not (tmp_path / "m2.npz").exists()
    assert main(["train", "nope", "--data", str(out), "--out", str(tmp_path / "m3.npz")]) == 2


def test_listing_imports_no_torch():
    code = ("import sys\nfrom ftamp.cli import main\n"
            "assert main(['dataset', '--list']) == 0 and main(['train', '--list']) == 0\n"
            "import ftamp.learning.dgcs.generators, ftamp.learning.dgcs.evaluate\n"
            "import ftamp.learning\n"
            "assert 'torch' not in sys.modules, 'torch was imported'\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120,
                   stdout=subprocess.DEVNULL)
