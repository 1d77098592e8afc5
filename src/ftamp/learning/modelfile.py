"""Model files: a trained model's parameters as `.npz` arrays plus a JSON manifest, torch-free.

A model file is an uncompressed ``.npz`` archive: one array per parameter (the names of the
model's ``state_dict``) and ``__manifest__``, a 0-d unicode array holding a JSON object::

    {"format": "ftamp-model", "version": 1,
     "model": "structured_analytic",             # the MODELS name
     "signature": "dgcs_pick_place/v1",         # the graph / feature signature it applies to
     "dataset": {"name", "signature", "content_hash", "items"},   # Dataset.ref()
     "seed": 0, "config": {...}, "metrics": {...},
     "code": {"ftamp": "0.1.0", "git": "<commit>"}, "saved": "<UTC time>"}

so ``numpy.load`` (or :func:`load_model`) reads it without torch, and a solver can tell from the
manifest alone whether the model fits a graph. :func:`save_model` writes atomically (a temporary
file in the same folder, then a rename); a trainer keeps its checkpoints in
:func:`partial_path` ``(PATH)`` (``PATH.partial.npz``), so an interrupted training leaves the
last checkpoint there and no half-written ``PATH``.
"""

from __future__ import annotations

import datetime as _dt
import io
import json
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ftamp.errors import InputError
from ftamp.learning.datasets import code_version, savez_deterministic, write_atomic

#: format id and version of a model file's manifest
FORMAT = "ftamp-model"
VERSION = 1

MANIFEST_KEY = "__manifest__"


def partial_path(path: str | os.PathLike[str]) -> Path:
    """Where a trainer keeps the checkpoints of the model file ``path``: ``X.partial.npz`` for
    ``X.npz`` (``path + ".partial.npz"`` for another suffix)."""
    p = Path(path)
    return p.with_name(p.name[:-4] + ".partial.npz") if p.name.endswith(".npz") else \
        p.with_name(p.name + ".partial.npz")


def save_model(path: str | os.PathLike[str], *, state: Mapping[str, Any],
               manifest: Mapping[str, Any]) -> Path:
    """Write a model file (atomically). ``state``: parameter name -> numeric array; ``manifest``:
    a JSON object with at least ``model`` and ``signature`` (strings); ``format``, ``version``,
    ``code`` and ``saved`` are filled in. :class:`~ftamp.errors.InputError` naming the field on
    bad input, before anything is written. Returns the path."""
    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder; a model file path is needed", source=str(path))
    man = dict(manifest)
    for key in ("model", "signature"):
        if not isinstance(man.get(key), str) or not man[key]:
            raise InputError("a model manifest needs a non-empty string", source=str(path),
                             field=key, value=man.get(key), has_value=True)
    man.setdefault("code", code_version())
    man.setdefault("saved", _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"))
    man["format"], man["version"] = FORMAT, VERSION
    try:
        text = json.dumps(man, sort_keys=True, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise InputError(f"the manifest must be JSON data ({exc})", source=str(path),
                         field="manifest") from None
    arrays: dict[str, np.ndarray] = {}
    for name, value in state.items():
        if not isinstance(name, str) or not name or name == MANIFEST_KEY:
            raise InputError("parameter names must be non-empty strings other than "
                             f"{MANIFEST_KEY!r}", source=str(path), field="state", value=name,
                             has_value=True)
        a = np.asarray(value)
        if a.dtype.kind not in "biuf":
            raise InputError(f"parameter {name!r} must be numeric, not {a.dtype}",
                             source=str(path), field=name, value=str(a.dtype))
        arrays[name] = a
    arrays[MANIFEST_KEY] = np.array(text)
    write_atomic(path, lambda f: savez_deterministic(f, arrays, compress=False))
    return path


def read_manifest(path: str | os.PathLike[str]) -> dict:
    """Only the manifest of a model file (the parameters are not read)."""
    return _open(Path(path), with_state=False)[0]


def _open(path: Path, *, with_state: bool) -> tuple[dict, dict[str, np.ndarray]]:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read the model file ({exc.strerror or exc})",
                         source=str(path)) from None
    try:
        with np.load(io.BytesIO(raw), allow_pickle=False) as z:
            if MANIFEST_KEY not in z.files:
                raise InputError(f"not an ftamp model file (no {MANIFEST_KEY})", source=str(path))
            man = json.loads(str(z[MANIFEST_KEY][()]))
            state = {k: z[k] for k in z.files if k != MANIFEST_KEY} if with_state else {}
    except InputError:
        raise
    except Exception as exc:  # a zip, npy or JSON that does not parse
        raise InputError(f"not an ftamp model file ({type(exc).__name__}: {exc})",
                         source=str(path)) from None
    if not isinstance(man, dict) or man.get("format") != FORMAT:
        raise InputError(f"not an ftamp model file (format must be {FORMAT!r})",
                         source=str(path), field="format",
                         value=man.get("format") if isinstance(man, dict) else None,
                         has_value=True)
    if man.get("version") != VERSION:
        raise InputError(f"unsupported model file version (this ftamp reads {VERSION})",
                         source=str(path), field="version", value=man.get("version"),
                         has_value=True)
    return man, state


def load_model(path: str | os.PathLike[str], *, expect_model: str | None = None,
               expect_signature: str | None = None) -> tuple[dict, dict[str, np.ndarray]]:
    """Read a model file: ``(manifest, state)``. A file of another model or signature than
    expected is an :class:`~ftamp.errors.InputError` naming both."""
    path = Path(path)
    man, state = _open(path, with_state=True)
    if expect_model is not None and man.get("model") != expect_model:
        raise InputError(f"the file holds model {man.get('model')!r}, expected {expect_model!r}",
                         source=str(path), field="model", value=man.get("model"),
                         has_value=True)
    if expect_signature is not None and man.get("signature") != expect_signature:
        raise InputError(f"the model's signature {man.get('signature')!r} does not match "
                         f"{expect_signature!r}", source=str(path), field="signature",
                         value=man.get("signature"), has_value=True)
    return man, state
