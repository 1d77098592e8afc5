"""ftamp.learning.modelfile: the round trip, the checks on load, atomic writes, no torch."""

from __future__ import annotations

import io
import json
import zipfile

import numpy as np
import pytest

from ftamp.errors import InputError
from ftamp.learning.modelfile import load_model, partial_path, read_manifest, save_model


def _state():
    rng = np.random.default_rng(0)
    return {"gen.0.weight": rng.normal(size=(4, 3)).astype(np.float32),
            "gen.0.bias": np.zeros(4, np.float32), "steps": np.array(12, np.int64)}


def _manifest(**kw):
    return {"model": "structured", "signature": "dgcs_pick_place/v1",
            "dataset": {"name": "dgcs_pick_place", "signature": "dgcs_pick_place/v1",
                        "content_hash": "ab" * 32, "items": 10},
            "seed": 3, "config": {"size": "small"}, "metrics": {"success": 0.5}, **kw}


def test_round_trip(tmp_path):
    path = save_model(tmp_path / "m.npz", state=_state(), manifest=_manifest())
    man, state = load_model(path, expect_model="structured", expect_signature="dgcs_pick_place/v1")
    assert set(state) == set(_state())
    for k, v in _state().items():
        assert state[k].dtype == v.dtype and np.array_equal(state[k], v)
    assert man["format"] == "ftamp-model" and man["version"] == 1
    assert man["metrics"] == {"success": 0.5} and man["seed"] == 3
    assert man["code"]["ftamp"] and man["saved"]
    assert read_manifest(path) == man
    # readable with numpy alone: the parameters and the manifest as a JSON string
    with np.load(path, allow_pickle=False) as z:
        assert json.loads(str(z["__manifest__"][()]))["model"] == "structured"
    assert list(tmp_path.iterdir()) == [path]          # no temporary file left


def test_mismatches_name_both(tmp_path):
    path = save_model(tmp_path / "m.npz", state=_state(), manifest=_manifest())
    with pytest.raises(InputError) as exc:
        load_model(path, expect_signature="dgcs_handover/v1")
    assert "'dgcs_pick_place/v1'" in str(exc.value) and "'dgcs_handover/v1'" in str(exc.value)
    assert str(path) in str(exc.value)
    with pytest.raises(InputError) as exc:
        load_model(path, expect_model="big")
    assert "'structured'" in str(exc.value) and "'big'" in str(exc.value)


def test_bad_files_and_bad_input(tmp_path):
    for name, data in (("text.npz", b"not a zip"), ("empty.npz", b"")):
        (tmp_path / name).write_bytes(data)
        with pytest.raises(InputError, match="not an ftamp model file"):
            load_model(tmp_path / name)
    np.savez(tmp_path / "plain.npz", w=np.ones(2))
    with pytest.raises(InputError, match="no __manifest__"):
        load_model(tmp_path / "plain.npz")
    with pytest.raises(InputError, match="cannot read"):
        load_model(tmp_path / "missing.npz")
    buf = io.BytesIO()
    np.savez(buf, __manifest__=np.array(json.dumps({"format": "ftamp-model", "version": 9})))
    (tmp_path / "v9.npz").write_bytes(buf.getvalue())
    with pytest.raises(InputError, match="version"):
        load_model(tmp_path / "v9.npz")
    target = tmp_path / "keep.npz"
    save_model(target, state=_state(), manifest=_manifest())
    before = target.read_bytes()
    for state, man, field in (({"w": np.array(["a"])}, _manifest(), "w"),
                              ({"__manifest__": np.ones(1)}, _manifest(), "state"),
                              (_state(), {"signature": "x/v1"}, "model"),
                              (_state(), _manifest(metrics={"x": object()}), "manifest")):
        with pytest.raises(InputError) as exc:
            save_model(target, state=state, manifest=man)
        assert exc.value.field == field
    assert target.read_bytes() == before               # a refused save leaves the old file
    with pytest.raises(InputError, match="folder"):
        save_model(tmp_path, state=_state(), manifest=_manifest())


def test_partial_path_and_entry_times(tmp_path):
    assert partial_path(tmp_path / "m.npz") == tmp_path / "m.partial.npz"
    assert partial_path(tmp_path / "model") == tmp_path / "model.partial.npz"
    path = save_model(tmp_path / "m.npz", state=_state(), manifest=_manifest(saved="t"))
    again = save_model(tmp_path / "n.npz", state=_state(), manifest=_manifest(saved="t"))
    assert path.read_bytes() == again.read_bytes()     # fixed entry times: same bytes
    with zipfile.ZipFile(path) as zf:
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}
