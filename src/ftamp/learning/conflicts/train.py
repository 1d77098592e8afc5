"""Training, model files and prediction of the conflict classifiers (the ``gnn``, ``mlp`` and
``mlp_seq`` entries of :data:`ftamp.learning.registry.MODELS`).

A trainer (``train_gnn`` / ``train_mlp`` / ``train_mlp_seq``, the learning frame's contract
``fn(data, out, *, seed, size, progress) -> metrics``) holds back the last
``HOLDOUT`` fraction of the dataset's items (at least one), trains on the others with the
weighted binary cross-entropy of the thesis (positives — variables in a conflict — weighted by
negatives / positives), and writes the model file with
:func:`ftamp.learning.modelfile.save_model`: the parameters and a manifest with the model
name, the item layout's signature (:data:`~.graph.LAYOUT_SIGNATURE`), the hyperedge-type
vocabulary (name, arity) learned from the data, the hyper-parameters, the dataset reference
(name, signature, content hash), the seed and the held-back metrics.

``size``: ``"small"`` (what the tests train in seconds) or ``"full"`` (:data:`SIZES`).

:func:`load` reads a model file back (:class:`ConflictModel`); a file of another model or
layout raises :class:`~ftamp.errors.InputError` naming both signatures.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from ftamp.errors import InputError
from ftamp.learning.conflicts.graph import LAYOUT_SIGNATURE, unpack_strings
from ftamp.learning.conflicts.models import Batch, build_model, collate, torch_threads
from ftamp.learning.modelfile import load_model, save_model

__all__ = ["HOLDOUT", "SIZES", "train_gnn", "train_mlp", "train_mlp_seq", "train", "load",
           "ConflictModel", "accuracy", "vocabulary"]

#: fraction of a dataset's items held back for the metrics a trainer reports
HOLDOUT = 0.2
#: hyper-parameters per model and size: ``small`` trains in seconds (the tests), ``full`` is
#: what the packaged model and the docs' tables use (chosen on 121 gnn_train NLPs: hidden 32
#: over-fitted there, and weight decay raised the held-back infeasible accuracy 78.5 -> 80.6 %)
SIZES: dict[str, dict[str, dict]] = {
    "gnn": {"small": {"hidden": 16, "message": 16, "iterations": 3, "epochs": 30, "lr": 1e-2,
                      "batch": 32},
            "full": {"hidden": 16, "message": 16, "iterations": 3, "epochs": 100, "lr": 3e-3,
                     "batch": 16, "weight_decay": 1e-3}},
    "mlp": {"small": {"hidden": 32, "max_len": 10, "epochs": 40, "lr": 1e-2, "batch": 16},
            "full": {"hidden": 64, "max_len": 10, "epochs": 100, "lr": 3e-3, "batch": 16,
                     "weight_decay": 1e-3}},
    "mlp_seq": {"small": {"hidden": 32, "epochs": 40, "lr": 1e-2, "batch": 16},
                "full": {"hidden": 64, "epochs": 100, "lr": 3e-3, "batch": 16,
                         "weight_decay": 1e-3}},
}


def vocabulary(items: Sequence[Mapping[str, np.ndarray]]) -> list[tuple[str, int]]:
    """The hyperedge types (name, arity) of ``items``, sorted by name."""
    seen: dict[str, int] = {}
    for it in items:
        names = unpack_strings(it["etypes"])
        ptr = it["edge_ptr"]
        for e, t in enumerate(it["edge_type"]):
            seen.setdefault(names[int(t)], int(ptr[e + 1] - ptr[e]))
    return sorted(seen.items())


def _vocab_hash(types: Sequence[tuple[str, int]]) -> str:
    return hashlib.sha256(json.dumps([list(t) for t in types]).encode()).hexdigest()[:12]


def accuracy(p_conflict: np.ndarray, y: np.ndarray, threshold: float = 0.5) -> dict[str, float]:
    """Accuracy on feasible variables (y = 0) and on infeasible ones (y = 1), in %, the thesis'
    pair; NaN for a class that does not occur."""
    pred = p_conflict >= threshold
    feas, inf = y < 0.5, y >= 0.5
    return {"acc_feasible": float(100 * np.mean(~pred[feas])) if feas.any() else float("nan"),
            "acc_infeasible": float(100 * np.mean(pred[inf])) if inf.any() else float("nan"),
            "n_feasible": int(feas.sum()), "n_infeasible": int(inf.sum())}


@dataclass
class ConflictModel:
    """A trained classifier with its manifest: :meth:`predict` gives P(in a conflict) per node."""

    name: str
    manifest: dict
    net: nn.Module
    vocab: dict[str, int]

    def predict_batch(self, batch: Batch) -> np.ndarray:
        self.net.eval()
        with torch.no_grad(), torch_threads(1):
            return torch.sigmoid(self.net(batch)).numpy()

    def predict(self, items: Sequence[Mapping[str, np.ndarray]]) -> list[np.ndarray]:
        """P(variable in a minimal infeasible subgraph), one array per item."""
        if not items:
            return []
        p = self.predict_batch(collate(items, self.vocab))
        sizes = np.cumsum([len(it["x"]) for it in items])[:-1]
        return np.split(p, sizes)


def _batches(items, vocab, size: int, rng: np.random.Generator) -> list[Batch]:
    order = rng.permutation(len(items))
    return [collate([items[i] for i in order[s:s + size]], vocab)
            for s in range(0, len(items), size)]


def train(name: str, data, out: Path, *, seed: int = 0, size: str = "small",
          progress: Callable[[dict], None] | None = None) -> dict:
    """Train model ``name`` (``gnn``, ``mlp``, ``mlp_seq``) on ``data`` (a
    :class:`~ftamp.learning.datasets.Dataset` or a list of items) into the model file ``out``;
    returns the held-back metrics (see the module docstring). Runs on one torch thread."""
    with torch_threads(1):
        return _train(name, data, out, seed=seed, size=size, progress=progress)


def _train(name: str, data, out: Path, *, seed: int, size: str,
           progress: Callable[[dict], None] | None) -> dict:
    if size not in ("small", "full"):
        raise InputError("size must be 'small' or 'full'", field="size", value=size)
    items = [arrays for _, arrays in data.items()] if hasattr(data, "items") else list(data)
    if len(items) < 2:
        raise InputError("a conflict model needs at least 2 items (one is held back)",
                         field="data", value=len(items))
    hyper = dict(SIZES[name][size])
    n_hold = max(1, int(round(HOLDOUT * len(items))))
    train_items, held = items[:-n_hold], items[-n_hold:]
    types = vocabulary(items)
    vocab = {t: i for i, (t, _) in enumerate(types)}
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    net = build_model(name, hyper, types)
    y_all = np.concatenate([it["y"] for it in train_items])
    pos = float(y_all.sum())
    pos_weight = torch.tensor((len(y_all) - pos) / max(pos, 1.0))
    loss_fn = nn.BCEWithLogitsLoss(pos_weight=pos_weight)
    opt = torch.optim.Adam(net.parameters(), lr=float(hyper["lr"]),
                           weight_decay=float(hyper.get("weight_decay", 0.0)))
    batches = _batches(train_items, vocab, int(hyper["batch"]), rng)
    loss_v = float("nan")
    for epoch in range(int(hyper["epochs"])):
        net.train()
        total = 0.0
        for b in (batches[i] for i in rng.permutation(len(batches))):
            opt.zero_grad()
            loss = loss_fn(net(b), b.y)
            loss.backward()
            opt.step()
            total += float(loss.detach())
        loss_v = total / len(batches)
        if progress is not None and (epoch % 10 == 9 or epoch == int(hyper["epochs"]) - 1):
            progress({"epoch": epoch + 1, "loss": round(loss_v, 5)})
    model = ConflictModel(name, {}, net, vocab)
    p_held = np.concatenate(model.predict(held))
    metrics = {**accuracy(p_held, np.concatenate([it["y"] for it in held])),
               "train_items": len(train_items), "held_items": len(held),
               "final_loss": loss_v}
    ref = data.ref() if hasattr(data, "ref") else {"name": "<items>", "items": len(items)}
    state = {k: v.detach().numpy().copy() for k, v in net.state_dict().items()}
    save_model(out, state=state, manifest={
        "model": f"conflicts_{name}", "signature": LAYOUT_SIGNATURE, "architecture": name,
        "vocabulary": [list(t) for t in types], "vocabulary_hash": _vocab_hash(types),
        "hyper": hyper, "size": size, "dataset": ref, "seed": seed, "metrics": metrics})
    return metrics


def train_gnn(data, out: Path, *, seed: int = 0, size: str = "small", progress=None) -> dict:
    """The GNN (trainer ``gnn``)."""
    return train("gnn", data, out, seed=seed, size=size, progress=progress)


def train_mlp(data, out: Path, *, seed: int = 0, size: str = "small", progress=None) -> dict:
    """The MLP baseline (trainer ``mlp``)."""
    return train("mlp", data, out, seed=seed, size=size, progress=progress)


def train_mlp_seq(data, out: Path, *, seed: int = 0, size: str = "small", progress=None) -> dict:
    """The MLP-SEQ baseline (trainer ``mlp_seq``)."""
    return train("mlp_seq", data, out, seed=seed, size=size, progress=progress)


def load(path: str | Path, *, architecture: str | None = None) -> ConflictModel:
    """A model file written by :func:`train`. Another layout signature, another model than
    ``conflicts_<architecture>`` (when given) or a file whose parameters do not fit its own
    vocabulary raise :class:`~ftamp.errors.InputError` naming both."""
    expect = f"conflicts_{architecture}" if architecture else None
    man, state = load_model(path, expect_model=expect, expect_signature=LAYOUT_SIGNATURE)
    name = man.get("architecture")
    if name not in SIZES or not str(man.get("model", "")).startswith("conflicts_"):
        raise InputError("not a conflict model file", source=str(path), field="model",
                         value=man.get("model"), has_value=True)
    types = [(str(t), int(a)) for t, a in man["vocabulary"]]
    if _vocab_hash(types) != man.get("vocabulary_hash"):
        raise InputError(f"the vocabulary's hash {_vocab_hash(types)} does not match the "
                         f"manifest's {man.get('vocabulary_hash')}", source=str(path),
                         field="vocabulary_hash")
    net = build_model(name, man["hyper"], types)
    try:
        net.load_state_dict({k: torch.from_numpy(np.asarray(v)) for k, v in state.items()})
    except RuntimeError as exc:
        raise InputError(f"the parameters do not fit the model's layout ({exc})",
                         source=str(path), field="state") from None
    return ConflictModel(name, man, net, {t: i for i, (t, _) in enumerate(types)})
