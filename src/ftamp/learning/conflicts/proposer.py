"""The GNN as a *conflict proposer* for the Factored-NLP Planner (thesis ch. 9, "Integration in
a Conflict-Based TAMP Planner"). The planner reaches it by name
(:func:`ftamp.solvers.conflicts.load_proposer` imports this module only when a model is asked
for), so ``ftamp solve`` with another solver never imports torch.

The protocol: ``scores(graph, nlp) -> {variable key: ŷ}``, the thesis' feasibility score
ŷ = 1 − P(in a minimal infeasible subgraph) of every variable of ``nlp`` (a keyframe NLP of
``graph``). A score is only a proposal; the planner confirms every candidate with the solver
(:func:`ftamp.solvers.conflicts.proposal_extract`).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from ftamp.errors import InputError
from ftamp.learning.conflicts.graph import LAYOUT_SIGNATURE, SCENE_DIM, TOKEN_DIM, encode_nlp
from ftamp.learning.modelfile import read_manifest

__all__ = ["GNNProposer", "DEFAULT_MODEL"]

logger = logging.getLogger(__name__)

#: the model file shipped with the package (``gnn_model=default``)
DEFAULT_MODEL = Path(__file__).resolve().parent / "model_files" / "gnn_train_v1.npz"


class GNNProposer:
    """Feasibility scores from a trained ``gnn`` model file (a
    :class:`~ftamp.learning.conflicts.train.ConflictModel`)."""

    def __init__(self, model, source: str = ""):
        if model.name != "gnn":
            raise ValueError(f"the conflict proposer needs a gnn model, not {model.name}")
        self.model = model
        self.source = source
        #: hyperedges seen whose type the model's vocabulary lacks (they send no message)
        self.unknown_types = 0
        self.calls = 0

    @classmethod
    def from_file(cls, path: str | Path) -> "GNNProposer":
        """``path``: a model file, or ``default`` for :data:`DEFAULT_MODEL`. Its manifest is
        checked before torch is imported: a file of another model or layout is an
        :class:`~ftamp.errors.InputError` naming both, at no torch import cost."""
        p = DEFAULT_MODEL if str(path) == "default" else Path(path)
        man = read_manifest(p)
        if man.get("signature") != LAYOUT_SIGNATURE:
            raise InputError(f"the model's signature {man.get('signature')!r} does not match "
                             f"{LAYOUT_SIGNATURE!r}", source=str(p), field="signature",
                             value=man.get("signature"), has_value=True)
        if man.get("model") != "conflicts_gnn":
            raise InputError(f"the file holds model {man.get('model')!r}, expected "
                             "'conflicts_gnn'", source=str(p), field="model",
                             value=man.get("model"), has_value=True)
        from ftamp.learning.conflicts.train import load   # imports torch

        return cls(load(p, architecture="gnn"), str(p))

    def scores(self, graph, nlp) -> dict[str, float]:
        enc = encode_nlp(nlp, graph.domain.world)
        item = enc.arrays()
        # the GNN reads the graph only: no plan tokens, no scene vector
        item["tokens"] = np.zeros((0, TOKEN_DIM), dtype=np.float32)
        item["scene"] = np.zeros(SCENE_DIM, dtype=np.float32)
        from ftamp.learning.conflicts.models import collate

        batch = collate([item], self.model.vocab)
        if batch.unknown_types:
            if not self.unknown_types:      # once per proposer; the planner's stats count them
                logger.warning("%d hyperedges of types unknown to %s send no message",
                               batch.unknown_types, self.source)
            self.unknown_types += batch.unknown_types
        p = self.model.predict_batch(batch)
        self.calls += 1
        return {k: float(1.0 - pk) for k, pk in zip(enc.keys, p)}
