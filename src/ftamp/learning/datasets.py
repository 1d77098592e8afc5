"""Datasets of generated items: resumable generation through the runner, `.npz` shards, a manifest.

A dataset is made by a *generator* (a :class:`~ftamp.learning.registry.DatasetSpec`'s ``fn``)::

    fn(index: int, seed: int, **params) -> dict[str, numpy.ndarray] | None

called once per *index* 0, 1, 2, ... with the item seed :func:`item_seed` ``(seed, index)``; it
returns one item's named arrays (shapes may differ between items) or ``None`` when that seed gives
no item (a *rejection*: e.g. the solver found no solution of the scene it drew). The dataset of
``n`` items is the first ``n`` accepted indices, so its content depends on the seed, the
parameters and the generator only -- not on the number of workers or on how often it was resumed.

:func:`generate` cuts the indices into chunks of ``chunk`` consecutive indices, runs each chunk as
one :class:`ftamp.runner.Job` (:func:`run_chunk`, a fresh worker process per chunk, on a
:class:`~ftamp.runner.LocalPool` by default or a :class:`~ftamp.runner.RayExecutor`), and each job
writes its accepted items to one shard ``OUT/shards/NNNNNN.npz`` (written to a temporary name,
then renamed) and returns the shard's metadata as its record. The runner's JSON-lines store
``OUT/jobs.jsonl`` makes generation resumable: a killed run continues with the chunks that have no
record (a chunk killed half-way is run again and rewrites the same shard), and calling it again
with a larger ``n`` only adds chunks. ``OUT/manifest.json`` (written atomically, before the first
job and after every chunk) says what the folder holds (:class:`Manifest`).

Layout::

    OUT/manifest.json        format, dataset, generator, params, seed, signature, code version,
                             n, items, rejected, shards (file, sha256, indices, rejected), times
    OUT/jobs.jsonl           the runner's store (one record per chunk run)
    OUT/shards/000000.npz    arrays "<index>/<name>" of each accepted item of chunk 0

:func:`open_dataset` reads it back (:class:`Dataset`): ``len``, iteration over
``(index, {name: array})`` in index order, every shard's sha256 checked when it is first read
(or all at once with :meth:`Dataset.verify`).
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import io
import json
import logging
import math
import os
import re
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np

from ftamp.errors import FtampError, InputError
from ftamp.learning.registry import DatasetSpec, dataset_spec

logger = logging.getLogger(__name__)

#: format id and version of ``manifest.json``
FORMAT = "ftamp-dataset"
VERSION = 1

MANIFEST_NAME = "manifest.json"
STORE_NAME = "jobs.jsonl"
SHARD_DIR = "shards"

#: indices per chunk (one job, one shard) when neither the call nor the folder says otherwise
DEFAULT_CHUNK = 16

#: ``progress(items, n, info)``: ``items`` accepted so far (at most ``n``), ``info`` has
#: ``chunks`` (done), ``rejected``, ``wall_s`` and ``rate`` (items per second in this call)
ProgressCallback = Callable[[int, int, dict], None]

_NAME_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")


class GenerationError(FtampError):
    """A chunk of a generation failed (its generator raised, or its worker died or timed out).
    The chunks done so far are kept; calling :func:`generate` again runs the failed ones anew."""


# ------------------------------------------------------------------------------------------------
# small helpers
# ------------------------------------------------------------------------------------------------

def item_seed(seed: int, index: int) -> int:
    """The seed of item ``index`` of a dataset generated with ``seed`` (a 63-bit integer from
    ``numpy.random.SeedSequence([seed, index])``: independent streams per index)."""
    state = np.random.SeedSequence([int(seed), int(index)]).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & ((1 << 63) - 1)


def sha256_file(path: str | os.PathLike[str]) -> str:
    """Hex sha256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write_atomic(path: str | os.PathLike[str], write: Callable[[Any], None]) -> None:
    """Write a file by ``write(binary_file)`` into a temporary file of the same folder, fsync,
    then rename it over ``path``: a reader sees the old file or the whole new one, never a part."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.tmp-")
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def savez_deterministic(f: Any, arrays: Mapping[str, np.ndarray], *, compress: bool = True) -> None:
    """``numpy.savez(_compressed)`` with fixed zip entry times (1980-01-01), so that the same
    arrays give the same bytes -- and the same sha256 -- whenever they are written
    (``numpy.savez`` stamps each entry with the current time). ``numpy.load`` reads it."""
    import zipfile

    method = zipfile.ZIP_DEFLATED if compress else zipfile.ZIP_STORED
    with zipfile.ZipFile(f, mode="w", compression=method, allowZip64=True) as zf:
        for name, a in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = method
            info.external_attr = 0o644 << 16
            with zf.open(info, "w", force_zip64=True) as entry:
                np.lib.format.write_array(entry, np.asanyarray(a), allow_pickle=False)


_GIT_COMMIT: dict[str, str | None] = {}


def code_version() -> dict:
    """``{"ftamp": __version__, "git": commit or None}``: the commit is read (``git rev-parse
    HEAD``, 5 s limit) only when ftamp runs from a checkout (a ``.git`` beside ``src/``)."""
    import ftamp

    root = Path(ftamp.__file__).resolve().parents[2]
    key = str(root)
    if key not in _GIT_COMMIT:
        commit = None
        if (root / ".git").exists():
            try:
                out = subprocess.run(["git", "-C", key, "rev-parse", "HEAD"], capture_output=True,
                                     text=True, timeout=5, check=False)
                commit = out.stdout.strip() or None if out.returncode == 0 else None
            except (OSError, subprocess.SubprocessError):
                commit = None
        _GIT_COMMIT[key] = commit
    return {"ftamp": ftamp.__version__, "git": _GIT_COMMIT[key]}


def _utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def _check_item(item: Any, fn: str, index: int) -> dict[str, np.ndarray]:
    """A generator's return value as ``{name: numeric array}``; InputError naming what is wrong."""
    src = f"{fn}(index={index})"
    if not isinstance(item, Mapping) or not item:
        raise InputError("a generator must return a non-empty dict of arrays or None",
                         source=src, field="return", value=type(item).__name__)
    out = {}
    for name, arr in item.items():
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise InputError("array names must be identifiers (letters, digits, _ . -)",
                             source=src, field="return", value=name, has_value=True)
        a = np.asarray(arr)
        if a.dtype.kind not in "biuf":
            raise InputError(f"array {name!r} must be numeric or boolean, not {a.dtype}",
                             source=src, field=name, value=str(a.dtype))
        out[name] = a
    return out


# ------------------------------------------------------------------------------------------------
# the job: one chunk of indices -> one shard
# ------------------------------------------------------------------------------------------------

def shard_name(chunk: int) -> str:
    """The file name of chunk ``chunk``'s shard."""
    return f"{chunk:06d}.npz"


def run_chunk(*, generator: str, params: dict, seed: int, chunk: int, chunk_size: int,
              out_dir: str) -> dict:
    """Run the generator on the indices of chunk ``chunk`` and write their shard (the body of a
    generation job; runs in a runner worker). Returns the shard's metadata: ``chunk``, ``file``
    (``None`` when every index was rejected), ``sha256``, ``indices`` (accepted), ``rejected``."""
    from ftamp.runner import resolve_fn

    fn = resolve_fn(generator)
    accepted: list[int] = []
    rejected: list[int] = []
    arrays: dict[str, np.ndarray] = {}
    for index in range(chunk * chunk_size, (chunk + 1) * chunk_size):
        item = fn(index, item_seed(seed, index), **params)
        if item is None:
            rejected.append(index)
            continue
        for name, a in _check_item(item, generator, index).items():
            arrays[f"{index}/{name}"] = a
        accepted.append(index)
    meta: dict[str, Any] = {"chunk": chunk, "file": None, "sha256": None, "indices": accepted,
                            "rejected": rejected}
    if accepted:
        path = Path(out_dir) / SHARD_DIR / shard_name(chunk)
        write_atomic(path, lambda f: savez_deterministic(f, arrays))
        meta.update(file=f"{SHARD_DIR}/{shard_name(chunk)}", sha256=sha256_file(path))
    return meta


# ------------------------------------------------------------------------------------------------
# the manifest
# ------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Manifest:
    """What a dataset folder holds (``manifest.json``).

    ``shards`` lists the chunks done, in chunk order, each ``{"chunk", "file", "sha256",
    "indices", "rejected"}``; ``items`` is how many accepted items the dataset has (the first
    ``items`` accepted indices, at most ``n``), ``rejected`` how many indices were rejected in
    the chunks done; ``complete`` is ``items == n``.
    """

    dataset: str
    generator: str
    params: dict
    seed: int
    signature: str
    chunk: int
    n: int
    items: int
    rejected: int
    shards: tuple[dict, ...]
    code: dict
    created: str
    updated: str
    format: str = FORMAT
    version: int = VERSION

    @property
    def complete(self) -> bool:
        """Whether the folder has all ``n`` items it was asked for."""
        return self.items >= self.n

    def to_dict(self) -> dict:
        """The manifest as JSON data."""
        return {"format": self.format, "version": self.version, "dataset": self.dataset,
                "generator": self.generator, "params": self.params, "seed": self.seed,
                "signature": self.signature, "chunk": self.chunk, "n": self.n,
                "items": self.items, "rejected": self.rejected, "complete": self.complete,
                "code": self.code, "created": self.created, "updated": self.updated,
                "shards": list(self.shards)}

    @classmethod
    def from_dict(cls, data: Any, source: str = MANIFEST_NAME) -> "Manifest":
        """Read JSON data; :class:`~ftamp.errors.InputError` naming the field that is wrong."""
        if not isinstance(data, Mapping):
            raise InputError("a dataset manifest must be a JSON object", source=source)
        if data.get("format") != FORMAT:
            raise InputError(f"not a dataset manifest (format must be {FORMAT!r})",
                             source=source, field="format", value=data.get("format"),
                             has_value=True)
        if data.get("version") != VERSION:
            raise InputError(f"unsupported dataset manifest version (this ftamp reads {VERSION})",
                             source=source, field="version", value=data.get("version"),
                             has_value=True)
        types = {"dataset": str, "generator": str, "params": dict, "seed": int,
                 "signature": str, "chunk": int, "n": int, "items": int, "rejected": int,
                 "shards": list, "code": dict, "created": str, "updated": str}
        for key, typ in types.items():
            if key not in data:
                raise InputError("missing field", source=source, field=key)
            if not isinstance(data[key], typ) or isinstance(data[key], bool):
                raise InputError(f"must be a {typ.__name__}", source=source, field=key,
                                 value=data[key], has_value=True)
        for i, sh in enumerate(data["shards"]):
            if not isinstance(sh, Mapping) or not {"chunk", "file", "sha256", "indices",
                                                   "rejected"} <= set(sh):
                raise InputError("a shard needs chunk, file, sha256, indices, rejected",
                                 source=source, field=f"shards[{i}]", value=sh, has_value=True)
        return cls(dataset=data["dataset"], generator=data["generator"],
                   params=dict(data["params"]), seed=data["seed"], signature=data["signature"],
                   chunk=data["chunk"], n=data["n"], items=data["items"],
                   rejected=data["rejected"], shards=tuple(dict(s) for s in data["shards"]),
                   code=dict(data["code"]), created=data["created"], updated=data["updated"])

    def __repr__(self) -> str:
        return (f"Manifest(dataset={self.dataset!r}, signature={self.signature!r}, "
                f"seed={self.seed}, items={self.items}/{self.n}, rejected={self.rejected}, "
                f"shards={len(self.shards)})")


def read_manifest(out_dir: str | os.PathLike[str]) -> Manifest:
    """The manifest of a dataset folder; :class:`~ftamp.errors.InputError` naming the file when
    there is none or it does not parse."""
    path = Path(out_dir) / MANIFEST_NAME
    if not path.is_file():
        raise InputError("not a dataset folder (no manifest.json)", source=str(out_dir))
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"unreadable manifest ({exc})", source=str(path)) from None
    return Manifest.from_dict(data, source=str(path))


def _write_manifest(out_dir: Path, m: Manifest) -> None:
    text = json.dumps(m.to_dict(), indent=1) + "\n"
    write_atomic(out_dir / MANIFEST_NAME, lambda f: f.write(text.encode("utf-8")))


# ------------------------------------------------------------------------------------------------
# generate
# ------------------------------------------------------------------------------------------------

def _chunk_key(chunk: int, attempt: int) -> str:
    return f"chunk={chunk:06d}" + (f"/try={attempt}" if attempt else "")


_KEY_RE = re.compile(r"^chunk=(\d{6})(?:/try=(\d+))?$")


def _check_same(source: str, what: str, stored: Any, given: Any) -> None:
    if stored != given:
        raise InputError(f"the folder holds a dataset with {what} {stored!r}, this run asks for "
                         f"{given!r}; use another --out folder (or the folder's {what})",
                         source=source, field=what, value=given, has_value=True)


def _resolve_spec(name: str | DatasetSpec) -> DatasetSpec:
    return name if isinstance(name, DatasetSpec) else dataset_spec(name)


def _merged_params(spec: DatasetSpec, params: Mapping[str, Any] | None) -> dict:
    params = dict(params or {})
    unknown = sorted(set(params) - set(spec.params))
    if unknown:
        raise InputError(f"unknown parameter of dataset {spec.name!r} (known: "
                         f"{', '.join(sorted(spec.params)) or 'none'})", field="params",
                         value=unknown[0], has_value=True)
    merged = {**spec.params, **params}
    try:
        return json.loads(json.dumps(merged))
    except (TypeError, ValueError) as exc:
        raise InputError(f"parameters must be JSON values ({exc})", field="params",
                         value=merged, has_value=True) from None


def generate(name: str | DatasetSpec, n: int, out_dir: str | os.PathLike[str], *, seed: int = 0,
             params: Mapping[str, Any] | None = None, executor: Any = None,
             workers: int | None = None, chunk: int | None = None,
             progress: ProgressCallback | None = None,
             max_draws: int | None = None) -> Manifest:
    """Generate (or continue, or extend) dataset ``name`` with ``n`` items in ``out_dir``.

    ``name`` is a :data:`~ftamp.learning.registry.DATASETS` name or a
    :class:`~ftamp.learning.registry.DatasetSpec`; ``params`` override the spec's defaults (an
    unknown key is an :class:`~ftamp.errors.InputError`). ``executor`` defaults to
    ``LocalPool(workers)`` (``workers`` defaults to the CPU count, at most 4); ``chunk`` indices
    per job (default: the folder's, else :data:`DEFAULT_CHUNK`). Chunks are scheduled in rounds
    until ``n`` items are accepted; at most ``max_draws`` indices are drawn (default
    ``max(20 * n, 4 * chunk)``) before it stops with a :class:`GenerationError` saying how many
    were rejected. A folder made with another dataset, generator, signature, seed, parameters
    or chunk size is an :class:`~ftamp.errors.InputError` naming both values, before anything
    runs. A failed chunk raises :class:`GenerationError` after the round (the other chunks are
    kept; calling again runs it anew). Returns the manifest written.
    """
    from ftamp.runner import Job, LocalPool, ResultStore, run_jobs

    spec = _resolve_spec(name)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError("must be a positive integer", field="n", value=n, has_value=True)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError("must be a non-negative integer", field="seed", value=seed,
                         has_value=True)
    if chunk is not None and (isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1):
        raise InputError("must be a positive integer", field="chunk", value=chunk,
                         has_value=True)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise InputError("must be a positive integer", field="workers", value=workers,
                         has_value=True)
    merged = _merged_params(spec, params)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", source=str(out), field="out")
    prior = read_manifest(out) if (out / MANIFEST_NAME).exists() else None
    if prior is None and out.is_dir() and any(p.name != STORE_NAME for p in out.iterdir()) \
            and not (out / STORE_NAME).exists():
        raise InputError("the folder is not empty and holds no dataset; use an empty or new "
                         "folder", source=str(out), field="out")
    if prior is not None:
        src = str(out / MANIFEST_NAME)
        _check_same(src, "dataset", prior.dataset, spec.name)
        _check_same(src, "signature", prior.signature, spec.signature)
        _check_same(src, "generator", prior.generator, spec.fn)
        _check_same(src, "seed", prior.seed, seed)
        _check_same(src, "params", prior.params, merged)
        if chunk is not None:
            _check_same(src, "chunk", prior.chunk, chunk)
        chunk = prior.chunk
    chunk = chunk or DEFAULT_CHUNK
    if max_draws is None:
        max_draws = max(20 * n, 4 * chunk)
    created = prior.created if prior is not None else _utc_now()
    if executor is None:
        executor = LocalPool(workers=workers or max(1, min(4, os.cpu_count() or 1)))
    kwargs = {"generator": spec.fn, "params": merged, "seed": seed, "chunk_size": chunk,
              "out_dir": str(out.resolve())}
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()

    with ResultStore(out / STORE_NAME) as store:
        # the store outlives a deleted manifest: its records name the config they ran with
        for rec in store:
            kw = rec.get("kwargs") or {}
            for what, key, given in (("generator", "generator", spec.fn), ("seed", "seed", seed),
                                     ("params", "params", merged),
                                     ("chunk", "chunk_size", chunk)):
                _check_same(str(out / STORE_NAME), what, kw.get(key), given)

        def state() -> tuple[dict[int, dict], dict[int, int], dict[int, str]]:
            """ok chunks -> metadata, chunk -> attempts so far, failed chunk -> error."""
            ok: dict[int, dict] = {}
            tries: dict[int, int] = {}
            failed: dict[int, str] = {}
            for rec in store:
                m = _KEY_RE.match(rec["key"])
                if m is None:
                    continue
                c, attempt = int(m.group(1)), int(m.group(2) or 0)
                tries[c] = max(tries.get(c, 0), attempt + 1)
                if rec["status"] == "ok":
                    ok[c] = rec["result"]
                    failed.pop(c, None)
                elif c not in ok:
                    failed[c] = f"{rec['status']}: {rec.get('error') or ''}"
            for c, meta in list(ok.items()):   # a shard deleted since: run its chunk again
                if meta.get("file") and not (out / meta["file"]).is_file():
                    logger.warning("shard %s is missing; its chunk runs again", meta["file"])
                    del ok[c]
            return ok, tries, failed

        def manifest(ok: dict[int, dict]) -> Manifest:
            shards, items, rejected = [], 0, 0
            for c in range(0, max(ok, default=-1) + 1):
                if c not in ok:
                    break                      # items are the first accepted indices: no gaps
                meta = ok[c]
                shards.append(dict(meta))
                rejected += len(meta["rejected"])
                items += len(meta["indices"])
            m = Manifest(dataset=spec.name, generator=spec.fn, params=merged, seed=seed,
                         signature=spec.signature, chunk=chunk, n=n, items=min(items, n),
                         rejected=rejected, shards=tuple(shards), code=code_version(),
                         created=created, updated=_utc_now())
            _write_manifest(out, m)
            return m

        ok, tries, _ = state()
        m = manifest(ok)
        start_items = m.items
        while not m.complete:
            drawn = len(m.shards) * chunk
            if drawn >= max_draws:
                raise GenerationError(
                    f"{out}: only {m.items} of {n} items after {drawn} indices ({m.rejected} "
                    f"rejected by {spec.fn}); raise max_draws or check the generator")
            # enough further chunks for the missing items at the acceptance rate seen so far
            rate = max(m.items / drawn, 0.05) if drawn else 1.0
            more = math.ceil((n - m.items) / rate / chunk)
            last = min(len(m.shards) + more, math.ceil(max_draws / chunk))
            jobs = []
            for c in range(len(m.shards), last):
                if c not in ok:
                    jobs.append(Job(_chunk_key(c, tries.get(c, 0)),
                                    "ftamp.learning.datasets:run_chunk", {**kwargs, "chunk": c}))

            def on_record(done: int, total: int, rec: dict) -> None:
                mm = _KEY_RE.match(rec["key"])
                if rec["status"] == "ok" and mm is not None:
                    ok[int(mm.group(1))] = rec["result"]
                cur = manifest(ok)
                if progress is not None:
                    wall = time.monotonic() - t0
                    progress(cur.items, n, {"chunks": len(cur.shards), "rejected": cur.rejected,
                                            "wall_s": wall,
                                            "rate": (cur.items - start_items) / max(wall, 1e-9)})

            run_jobs(jobs, store, executor, progress=on_record)
            ok, tries, failed = state()
            m = manifest(ok)
            if failed:
                c = min(failed)
                raise GenerationError(f"{out}: chunk {c} (indices {c * chunk}..{(c + 1) * chunk - 1}) "
                                      f"failed; run again to retry it. {failed[c][-2000:]}")
    return m


# ------------------------------------------------------------------------------------------------
# reading
# ------------------------------------------------------------------------------------------------

class Dataset:
    """A generated dataset folder, read lazily: ``len(data)``, ``for index, arrays in data``.

    Each shard's sha256 is checked against the manifest when the shard is first read (an
    :class:`~ftamp.errors.InputError` naming the file otherwise); :meth:`verify` checks all of
    them at once. Only the first ``manifest.items`` accepted items belong to the dataset.
    """

    def __init__(self, root: str | os.PathLike[str], manifest: Manifest):
        self.root = Path(root)
        self.manifest = manifest
        self._cache: tuple[str, dict[str, np.ndarray]] | None = None

    def __len__(self) -> int:
        return self.manifest.items

    def __repr__(self) -> str:
        return f"Dataset({str(self.root)!r}, {self.manifest.signature!r}, items={len(self)})"

    @property
    def signature(self) -> str:
        """The schema id of the items (the spec's signature)."""
        return self.manifest.signature

    @property
    def content_hash(self) -> str:
        """sha256 over the signature, seed, parameters, the shards' hashes and the items used:
        what a model file records as the data it was trained on."""
        h = hashlib.sha256()
        h.update(json.dumps([self.signature, self.manifest.seed, self.manifest.params,
                             len(self)], sort_keys=True).encode())
        for sh in self._used_shards():
            h.update(f"{sh['file']}:{sh['sha256']}\n".encode())
        return h.hexdigest()

    def ref(self) -> dict:
        """The dataset as a model file names it: name, signature, content hash, items."""
        return {"name": self.manifest.dataset, "signature": self.signature,
                "content_hash": self.content_hash, "items": len(self)}

    def _used_shards(self) -> Iterator[dict]:
        left = len(self)
        for sh in self.manifest.shards:
            if left <= 0:
                return
            if sh["file"]:
                yield sh
                left -= len(sh["indices"])

    def _read_shard(self, sh: dict) -> dict[str, np.ndarray]:
        if self._cache is not None and self._cache[0] == sh["file"]:
            return self._cache[1]
        path = self.root / sh["file"]
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise InputError(f"cannot read a shard of the dataset ({exc.strerror or exc})",
                             source=str(path)) from None
        digest = hashlib.sha256(raw).hexdigest()
        if digest != sh["sha256"]:
            raise InputError(f"shard content does not match the manifest (sha256 {digest}, "
                             f"manifest {sh['sha256']})", source=str(path), field="sha256")
        with np.load(io.BytesIO(raw), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        self._cache = (sh["file"], arrays)
        return arrays

    def verify(self) -> None:
        """Check every shard's sha256 now (:class:`~ftamp.errors.InputError` on the first bad
        one)."""
        for sh in self._used_shards():
            path = self.root / sh["file"]
            if not path.is_file():
                raise InputError("a shard of the dataset is missing", source=str(path))
            digest = sha256_file(path)
            if digest != sh["sha256"]:
                raise InputError(f"shard content does not match the manifest (sha256 {digest}, "
                                 f"manifest {sh['sha256']})", source=str(path), field="sha256")

    def __iter__(self) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
        left = len(self)
        for sh in self._used_shards():
            arrays = self._read_shard(sh)
            for index in sh["indices"]:
                if left <= 0:
                    return
                prefix = f"{index}/"
                yield index, {k[len(prefix):]: v for k, v in arrays.items()
                              if k.startswith(prefix)}
                left -= 1

    def items(self) -> list[tuple[int, dict[str, np.ndarray]]]:
        """Every ``(index, arrays)`` in index order (reads all shards)."""
        return list(self)

    def stack(self, name: str) -> np.ndarray:
        """Array ``name`` of every item stacked along a new first axis (the items must agree on
        its shape; :class:`~ftamp.errors.InputError` naming the first that does not)."""
        rows = []
        for index, arrays in self:
            if name not in arrays:
                raise InputError("the item has no such array", source=f"{self.root} item {index}",
                                 field=name)
            if rows and arrays[name].shape != rows[0].shape:
                raise InputError(f"shape {arrays[name].shape} differs from the first item's "
                                 f"{rows[0].shape}", source=f"{self.root} item {index}",
                                 field=name)
            rows.append(arrays[name])
        if not rows:
            raise InputError("the dataset has no items", source=str(self.root), field=name)
        return np.stack(rows)


def open_dataset(root: str | os.PathLike[str],
                 expect: str | Sequence[str] | None = None) -> Dataset:
    """Open a dataset folder. ``expect``: the signature (or signatures) the caller can use; a
    folder holding another dataset is an :class:`~ftamp.errors.InputError` naming both
    signatures. A folder whose generation is not complete opens with the items it has."""
    m = read_manifest(root)
    if expect is not None:
        allowed = (expect,) if isinstance(expect, str) else tuple(expect)
        if allowed and m.signature not in allowed:
            raise InputError(f"the folder holds dataset {m.dataset!r} with signature "
                             f"{m.signature!r}; expected signature "
                             f"{' or '.join(repr(s) for s in allowed)}",
                             source=str(Path(root) / MANIFEST_NAME), field="signature",
                             value=m.signature)
    if m.items < m.n:
        logger.warning("%s: incomplete dataset (%d of %d items)", root, m.items, m.n)
    return Dataset(root, m)
