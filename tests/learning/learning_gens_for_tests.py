"""Tiny dataset generators for the tests of ftamp.learning.datasets (run in runner workers,
which find this module because the tests pass this folder as the pool's pythonpath)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from ftamp.learning.registry import DatasetSpec

HERE = Path(__file__).resolve().parent


def tiny(index: int, seed: int, *, width: int = 3, reject_every: int = 0,
         sleep_s: float = 0.0) -> dict | None:
    """A variable-shape item drawn from ``seed``; every ``reject_every``-th index (1, 1 + k, ...)
    is rejected; ``sleep_s`` per item makes a generation slow enough to be killed midway."""
    if sleep_s:
        time.sleep(sleep_s)
    if reject_every and index % reject_every == 1:
        return None
    rng = np.random.default_rng(seed)
    return {"x": rng.normal(size=(1 + index % 3, width)), "index": np.array([index]),
            "ok": np.array(rng.random() < 0.5)}


def fails_once(index: int, seed: int, *, flag_dir: str = "", fail_index: int = 5) -> dict | None:
    """Raises at ``fail_index`` until ``flag_dir/allow`` exists (a chunk that fails, then is
    retried by the next call)."""
    if index == fail_index and not os.path.exists(os.path.join(flag_dir, "allow")):
        raise RuntimeError(f"generator failure at index {index}")
    return {"v": np.array([seed % 1000], dtype=np.int64)}


def never(index: int, seed: int) -> dict | None:
    """Rejects every seed."""
    return None


def bad_item(index: int, seed: int) -> dict | None:
    """Returns something that is not an item."""
    return {"s": np.array(["text"])}


TINY = DatasetSpec("tiny", "learning_gens_for_tests:tiny", "test items of variable shape",
                   params={"width": 3, "reject_every": 0, "sleep_s": 0.0},
                   signature="tiny/v1")
TINY2 = DatasetSpec("tiny2", "learning_gens_for_tests:tiny", "the same items, another schema",
                    params={"width": 3, "reject_every": 0, "sleep_s": 0.0},
                    signature="tiny2/v1")
FAILS_ONCE = DatasetSpec("fails_once", "learning_gens_for_tests:fails_once",
                         "fails at one index until allowed",
                         params={"flag_dir": "", "fail_index": 5}, signature="fails_once/v1")
NEVER = DatasetSpec("never", "learning_gens_for_tests:never", "rejects everything",
                    signature="never/v1")
BAD_ITEM = DatasetSpec("bad_item", "learning_gens_for_tests:bad_item", "non-numeric arrays",
                       signature="bad_item/v1")


def mean_trainer(data, out, *, seed: int, size: str, progress) -> dict:
    """A "model" that is the mean of the items' ``x`` rows (enough to test ``ftamp train``)."""
    from ftamp.learning.modelfile import save_model

    rows = np.concatenate([arrays["x"] for _, arrays in data])
    progress({"step": 1, "rows": len(rows)})
    metrics = {"rows": int(len(rows))}
    save_model(out, state={"mean": rows.mean(axis=0)},
               manifest={"model": "mean", "signature": data.signature, "dataset": data.ref(),
                         "seed": seed, "config": {"size": size}, "metrics": metrics})
    return metrics
