"""Dataset items of the conflict model (thesis ch. 9, "Data Generation"): a random problem and
plan (:mod:`.problems`), its keyframe NLP as a graph (:mod:`.graph`) and its labels
(:mod:`.labels`). torch-free.

:func:`conflict_item` follows the learning frame's generator contract
``fn(index, seed, **params) -> dict[str, np.ndarray] | None`` and is deterministic in ``seed``.
The four datasets of the thesis are this one function with other parameters (their entries in
:data:`ftamp.learning.registry.DATASETS`): ``gnn_train`` (3 blocks + 2 obstacles, 2 Pandas,
plans of 4–7 actions), ``gnn_blocks`` (+2 blocks), ``gnn_robots`` (+1 Panda), ``gnn_actions``
(plans of 8–10).

An item's arrays (numeric only; names packed with :func:`~.graph.pack_strings`): the graph
(``keys``, ``x``, ``time``, ``entity``, ``etypes``, ``edge_type``, ``edge_ptr``, ``edge_nodes``),
the label ``y`` (1: the variable lies in some minimal infeasible subgraph), the conflicts as
variable sets (``conf_ptr``, ``conf_nodes``), the MLP baselines' inputs (``tokens`` A, ``scene``
C), the ``plan`` and the labelling's counters ``stats`` (conflicts, not minimal, NLP solves,
truncated, feasible).
"""

from __future__ import annotations

import numpy as np

from ftamp.learning.conflicts.graph import (LAYOUT_SIGNATURE, encode_nlp, pack_strings,
                                           plan_tokens, scene_vector)
from ftamp.learning.conflicts.labels import label_context, minimal_conflicts
from ftamp.learning.conflicts.problems import ProblemSpec, generate

__all__ = ["conflict_item", "DATASET_SIGNATURE", "item_nlp", "STATS_FIELDS", "dataset_spec"]

#: the version of the item arrays (bumped when their meaning changes) and the feature layout
DATASET_SIGNATURE = LAYOUT_SIGNATURE
STATS_FIELDS = ("n_conflicts", "not_minimal", "nlp_calls", "truncated", "feasible")



def _params(params: dict) -> dict:
    """The parameters of an item: ``gnn_train``'s defaults (the registry's table) overridden."""
    from ftamp.learning.registry import DATASETS

    return {**DATASETS["gnn_train"].params, **params}


def _spec(params: dict) -> ProblemSpec:
    return ProblemSpec(n_blocks=int(params["n_blocks"]), n_obstacles=int(params["n_obstacles"]),
                       n_robots=int(params["n_robots"]), min_actions=int(params["min_actions"]),
                       max_actions=int(params["max_actions"]), p_tower=float(params["p_tower"]))


def dataset_spec(name: str) -> ProblemSpec:
    """The problem spec of the conflict dataset ``name`` (``gnn_train``, ``gnn_blocks``, ...)."""
    from ftamp.learning.registry import DATASETS

    return _spec(_params(DATASETS[name].params))


def item_nlp(seed: int, **params):
    """(generated plan, PNTC graph, keyframe NLP) of the item of ``seed`` — what
    :func:`conflict_item` labels, rebuilt for the benchmarks; None when no plan exists."""
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.relax import keyframes_nlp

    p = _params(params)
    gen = generate(seed, _spec(p))
    if gen is None:
        return None
    graph = build_graph(gen.domain, gen.plan)
    return gen, graph, keyframes_nlp(graph)


def conflict_item(index: int, seed: int, **params) -> dict[str, np.ndarray] | None:
    """One labelled NLP (see the module docstring); None when the seed gives no plan of the
    asked length, (``infeasible_only``) a feasible keyframe NLP, or an infeasible one without a
    confirmed minimal conflict within the budget (it could not be labelled)."""
    p = _params(params)
    built = item_nlp(seed, **p)
    if built is None:
        return None
    gen, graph, kf = built
    ctx = label_context(seed, time_limit=float(p["time_limit"]), restarts=int(p["restarts"]))
    lab = minimal_conflicts(graph, kf, ctx, max_conflicts=int(p["max_conflicts"]),
                            nlp_budget=int(p["nlp_budget"]))
    if lab.feasible and p["infeasible_only"]:
        return None
    if not lab.feasible and not lab.conflicts:   # infeasible, but no minimal conflict in budget
        return None
    world = gen.domain.world
    enc = encode_nlp(kf, world)
    index_of = {k: i for i, k in enumerate(enc.keys)}
    y = np.zeros(len(enc.keys), dtype=np.float32)
    for k in lab.variables():
        y[index_of[k]] = 1.0
    conf_ptr, conf_nodes = [0], []
    for c in lab.conflicts:
        conf_nodes.extend(sorted({index_of[k] for f in c for k in f.keys}))
        conf_ptr.append(len(conf_nodes))
    out = enc.arrays()
    out.update({
        "y": y,
        "conf_ptr": np.array(conf_ptr, dtype=np.int64),
        "conf_nodes": np.array(conf_nodes, dtype=np.int64),
        "tokens": plan_tokens(gen.plan, world).astype(np.float32),
        "scene": scene_vector(world).astype(np.float32),
        "plan": pack_strings(gen.plan),
        "stats": np.array([len(lab.conflicts), lab.not_minimal, lab.nlp_calls,
                           int(lab.truncated), int(lab.feasible)], dtype=np.int64),
    })
    return out
