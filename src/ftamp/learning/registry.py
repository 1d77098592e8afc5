"""The named datasets and models of the learning layer: two literal tables, resolved lazily.

:data:`DATASETS` maps a dataset name (what ``ftamp dataset NAME`` takes) to a
:class:`DatasetSpec`; :data:`MODELS` maps a model name (``ftamp train MODEL``) to a
:class:`ModelSpec`. Both name their function by import path (``"module:function"``) and nothing
is imported until :meth:`DatasetSpec.resolve` / :meth:`ModelSpec.resolve` is called, so listing
the tables (``ftamp dataset --list``, ``ftamp train --list``) imports neither torch nor a
scenario's geometry. Adding a dataset or a model is one entry in a table.

A generator (``DatasetSpec.fn``) is ``fn(index: int, seed: int, **params) -> dict[str,
numpy.ndarray] | None``, deterministic in ``seed``: one item's named arrays, or ``None`` when this
seed gives no item (see :mod:`ftamp.learning.datasets`). A trainer (``ModelSpec.fn``) is
``fn(data: Dataset, out: pathlib.Path, *, seed: int, size: str, progress) -> dict``: it trains on
``data`` (``size`` ``"small"``: the reduced model the tests use, ``"full"``: the thesis' size),
writes the model file ``out`` with :func:`ftamp.learning.modelfile.save_model` (its
checkpoints, if any, in :func:`~ftamp.learning.modelfile.partial_path` ``(out)``) and returns its
metrics, a JSON object; ``progress(info: dict)`` may be called with e.g. ``{"step": 100,
"loss": 0.3}`` (``ftamp train`` prints it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ftamp.errors import UnknownNameError


@dataclass(frozen=True)
class DatasetSpec:
    """A named dataset: its generator ``fn`` (``"module:function"``), a one-line description, the
    generator's keyword parameters with their defaults, and the schema id ``signature`` (e.g.
    ``"dgcs_pick_place/v1"``) that its items follow and that models and folders are checked
    against. Change the signature's version when the items change meaning or layout."""

    name: str
    fn: str
    description: str
    params: Mapping[str, Any] = field(default_factory=dict)
    signature: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", dict(self.params))
        if not self.signature:
            object.__setattr__(self, "signature", f"{self.name}/v1")

    def __hash__(self) -> int:  # params is a dict
        return hash((self.name, self.fn, self.signature))

    def resolve(self) -> Callable[..., Any]:
        """Import and return the generator function."""
        from ftamp.runner import resolve_fn

        return resolve_fn(self.fn)


@dataclass(frozen=True)
class ModelSpec:
    """A named model: its trainer ``fn`` (``"module:function"``), a one-line description and the
    dataset names it trains on (``()``: any dataset)."""

    name: str
    fn: str
    description: str
    datasets: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "datasets", tuple(self.datasets))

    def resolve(self) -> Callable[..., Any]:
        """Import and return the trainer function."""
        from ftamp.runner import resolve_fn

        return resolve_fn(self.fn)


#: the parameters of the conflict datasets (gnn_train's; the other three change one or two)
_GNN_PARAMS = {"max_conflicts": 10, "nlp_budget": 150, "time_limit": 40.0, "restarts": 3,
               "infeasible_only": True, "p_tower": 0.5, "n_blocks": 3, "n_obstacles": 2,
               "n_robots": 2, "min_actions": 4, "max_actions": 7}

#: dataset name -> spec (one entry per dataset; the functions are imported only when used)
DATASETS: dict[str, DatasetSpec] = {
    # deep generative constraint sampling (thesis ch. 8): (tau image, diverse solutions) pairs
    "dgcs_pick_place": DatasetSpec(
        "dgcs_pick_place", "ftamp.learning.dgcs.generators:pick_place_item",
        "DGCS Pick and Place: Q moves a block into a goal region among 3-5 obstacles",
        {"attempts": 8, "n_solutions": 4, "obstacles_min": 3, "obstacles_max": 5, "tol": 1e-3,
         "distinct": 0.05}, "dgcs_pick_place/v1"),
    "dgcs_handover": DatasetSpec(
        "dgcs_handover", "ftamp.learning.dgcs.generators:handover_item",
        "DGCS Handover: Q picks a block, hands it to W, W places it; 3-5 obstacles",
        {"attempts": 4, "n_solutions": 4, "obstacles_min": 3, "obstacles_max": 5, "tol": 1e-3,
         "distinct": 0.05}, "dgcs_handover/v1"),
    "dgcs_assembly": DatasetSpec(
        "dgcs_assembly", "ftamp.learning.dgcs.generators:assembly_item",
        "DGCS Assembly: two mobile Pandas pick a block each and join them into a T; 3-5 "
        "obstacles",
        {"attempts": 4, "n_solutions": 4, "obstacles_min": 3, "obstacles_max": 5, "tol": 1e-3,
         "distinct": 0.05}, "dgcs_assembly/v1"),
    # conflict learning (thesis ch. 9): one generator, the four sets as its parameters
    "gnn_train": DatasetSpec(
        "gnn_train", "ftamp.learning.conflicts.data:conflict_item",
        "keyframe NLPs labelled with minimal conflicts: 3 blocks + 2 obstacles, 2 Pandas, "
        "4-7 actions",
        _GNN_PARAMS, "gnn_conflicts/v1"),
    "gnn_blocks": DatasetSpec(
        "gnn_blocks", "ftamp.learning.conflicts.data:conflict_item",
        "as gnn_train with 2 more blocks (+Blocks)", {**_GNN_PARAMS, "n_blocks": 5},
        "gnn_conflicts/v1"),
    "gnn_robots": DatasetSpec(
        "gnn_robots", "ftamp.learning.conflicts.data:conflict_item",
        "as gnn_train with a third Panda (+Robots)", {**_GNN_PARAMS, "n_robots": 3},
        "gnn_conflicts/v1"),
    "gnn_actions": DatasetSpec(
        "gnn_actions", "ftamp.learning.conflicts.data:conflict_item",
        "as gnn_train with plans of 8-10 actions (+Actions)",
        {**_GNN_PARAMS, "min_actions": 8, "max_actions": 10}, "gnn_conflicts/v1"),
}

#: the datasets the DGCS models train on
_DGCS = ("dgcs_pick_place", "dgcs_handover", "dgcs_assembly")

#: model name -> spec (one entry per model; the functions are imported only when used)
MODELS: dict[str, ModelSpec] = {
    # deep generative constraint sampling (thesis ch. 8): WGAN-GP warm starts, +analytic term
    "big": ModelSpec("big", "ftamp.learning.dgcs.train:train_big",
                     "DGCS Big NN: one WGAN-GP generator for all keyframe variables",
                     _DGCS),
    "big_analytic": ModelSpec("big_analytic", "ftamp.learning.dgcs.train:train_big_analytic",
                              "DGCS Big NN + the analytic constraint term",
                              _DGCS),
    "structured": ModelSpec("structured", "ftamp.learning.dgcs.train:train_structured",
                            "DGCS Structured NN: conditional generators p -> t -> q",
                            _DGCS),
    "structured_analytic": ModelSpec(
        "structured_analytic", "ftamp.learning.dgcs.train:train_structured_analytic",
        "DGCS Structured NN + the analytic constraint term",
        _DGCS),
    # beyond the thesis: a diffusion sampler composed over the same factored structure
    "diffusion": ModelSpec("diffusion", "ftamp.learning.dgcs.train:train_diffusion",
                           "DGCS baseline: denoising diffusion composed over the structured "
                           "factors", _DGCS),
    # conflict learning (thesis ch. 9): P(variable in a minimal infeasible subgraph)
    "gnn": ModelSpec("gnn", "ftamp.learning.conflicts.train:train_gnn",
                     "conflict GNN: message passing over the factored NLP's typed hyperedges",
                     ("gnn_train", "gnn_blocks", "gnn_robots", "gnn_actions")),
    "mlp": ModelSpec("mlp", "ftamp.learning.conflicts.train:train_mlp",
                     "conflict baseline MLP: a variable's features, the padded plan, the scene",
                     ("gnn_train", "gnn_blocks", "gnn_robots", "gnn_actions")),
    "mlp_seq": ModelSpec("mlp_seq", "ftamp.learning.conflicts.train:train_mlp_seq",
                         "conflict baseline MLP-SEQ: as mlp with the plan encoded by a GRU",
                         ("gnn_train", "gnn_blocks", "gnn_robots", "gnn_actions")),
}


def _lookup(table: dict, kind: str, name: str):
    try:
        return table[name]
    except (KeyError, TypeError):
        raise UnknownNameError(f"unknown {kind} (known: {', '.join(sorted(table)) or 'none'})",
                               field=kind, value=name, has_value=True) from None


def dataset_spec(name: str) -> DatasetSpec:
    """The spec of dataset ``name``; :class:`~ftamp.errors.UnknownNameError` listing the known
    names otherwise."""
    return _lookup(DATASETS, "dataset", name)


def model_spec(name: str) -> ModelSpec:
    """The spec of model ``name``; :class:`~ftamp.errors.UnknownNameError` listing the known
    names otherwise."""
    return _lookup(MODELS, "model", name)
