"""Finding one minimal infeasible subgraph (thesis ch. 9, Table "Finding one minimal infeasible
subgraph"): NLP solves and time of the learned extraction against the expert one and the
general and oracle baselines, on NLPs of a dataset folder that a model was not trained on.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/conflicts_extraction.py \\
        --data out/conflicts/actions --model out/conflicts/models/gnn.npz [--items 8] \\
        [--first 0] [--held] [--methods Expert,GNN+e,GNN+g1,Oracle]

Each item's keyframe NLP is rebuilt from its seed (``item_nlp``, checked against the stored
variable keys) and every method runs with a fresh oracle (no cache, no graph database; the
run's 3 restarts):

* ``Expert``  — the planner's extraction (time search, relaxations, convergence heuristic);
* ``GNN+e``   — thesis ch. 9's algorithm on the model's scores, Reduce = the expert extraction;
* ``GNN+g1``  — the same, Reduce = the deletion filter;
* ``General1`` — one solve of the whole NLP, then the deletion filter on it;
* ``General2`` — one solve of the whole NLP, then QuickXplain on it;
* ``Oracle``  — knows the item's first labelled conflict: one solve of the subgraph its
  variables induce, then the deletion filter.

Printed per method: mean NLP solves and seconds, both normalised by GNN+g1 (the thesis' unit),
and how many results are minimal (each one-factor-smaller subset feasible for a second oracle).
``--held``: only the last 20 % of the folder's items (the ones a trainer held back).
``--methods``: a comma-separated subset (default all but General1, which costs hundreds of
NLP solves per item: 231 and 135 s on average on two items of the tests' tiny_train).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ftamp.learning.conflicts.data import item_nlp
from ftamp.learning.conflicts.graph import unpack_strings
from ftamp.learning.conflicts.labels import is_minimal, label_context
from ftamp.learning.conflicts.proposer import GNNProposer
from ftamp.learning.conflicts.train import HOLDOUT
from ftamp.learning.datasets import item_seed, open_dataset
from ftamp.solvers.conflicts import (ExtractionConfig, Oracle, deletion_filter, extract_conflict,
                                     proposal_extract, quickxplain)

METHODS = ("Expert", "GNN+e", "GNN+g1", "General1", "General2", "Oracle")


def run_method(method, graph, kf, proposer, conflict_keys, seed):
    """(factors of the subgraph found or None, NLP solves, seconds) with a fresh oracle."""
    ctx = label_context(seed, time_limit=120.0)
    oracle = Oracle(ctx)
    cfg = ExtractionConfig(graph_database=False)
    t0 = time.perf_counter()
    if method == "Expert":
        c = extract_conflict(graph, oracle, cfg, kf)
        found = None if c is None else c.factors
    elif method in ("GNN+e", "GNN+g1"):
        scores = proposer.scores(graph, kf)
        c = proposal_extract(graph, oracle, cfg, kf, scores,
                             reduce="expert" if method == "GNN+e" else "deletion")
        found = None if c is None else c.factors
    elif method == "General1":
        found = None if oracle.feasible(kf) else list(deletion_filter(kf, oracle).factors)
    elif method == "General2":
        found = None if oracle.feasible(kf) else list(quickxplain(kf, oracle).factors)
    else:
        sub = kf.induced(conflict_keys)
        found = None if oracle.feasible(sub) else list(deletion_filter(sub, oracle).factors)
    return found, ctx.stats.nlp_calls, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, required=True)
    ap.add_argument("--model", type=Path, required=True)
    ap.add_argument("--items", type=int, default=8)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--held", action="store_true")
    ap.add_argument("--methods", default="Expert,GNN+e,GNN+g1,General2,Oracle")
    args = ap.parse_args()
    methods = [m for m in METHODS if m in args.methods.split(",")]
    if "GNN+g1" not in methods:
        raise SystemExit("--methods must include GNN+g1 (the unit of the table)")
    data = open_dataset(args.data)
    man = data.manifest
    items = data.items()
    if args.held:
        items = items[-max(1, int(round(HOLDOUT * len(items)))):]
    items = items[args.first:args.first + args.items]
    proposer = GNNProposer.from_file(args.model)
    res = {m: [] for m in methods}
    for index, arr in items:
        seed = item_seed(man.seed, index)
        gen, graph, kf = item_nlp(seed, **man.params)
        keys = unpack_strings(arr["keys"])
        if list(kf.keys) != keys:
            raise SystemExit(f"item {index}: the rebuilt NLP differs from the stored one "
                             "(the code changed since the dataset was made)")
        ptr, cn = arr["conf_ptr"], arr["conf_nodes"]
        first = [keys[i] for i in cn[ptr[0]:ptr[1]]]
        check = Oracle(label_context(seed + 1))
        line = [f"item {index:4d} ({len(gen.plan)} actions, {len(kf.keys)} vars)"]
        for m in methods:
            found, n, t = run_method(m, graph, kf, proposer, first, seed)
            minimal = found is not None and is_minimal(list(found), kf, check)
            res[m].append((n, t, found is not None, minimal))
            verdict = "min" if minimal else ("found" if found else "-")
            line.append(f"{m} {n:3d} NLPs {t:6.2f} s {verdict}")
        print(" | ".join(line), flush=True)
    base_n = np.mean([r[0] for r in res["GNN+g1"]])
    base_t = np.mean([r[1] for r in res["GNN+g1"]])
    print(f"\n{len(items)} NLPs of {args.data} ({man.dataset}); model {args.model}")
    print(f"{'method':10s} {'NLPs':>8s} {'time s':>8s} {'NLPs/g1':>8s} {'time/g1':>8s} "
          f"{'found':>6s} {'minimal':>8s}")
    for m in methods:
        r = res[m]
        n, t = np.mean([x[0] for x in r]), np.mean([x[1] for x in r])
        print(f"{m:10s} {n:8.1f} {t:8.2f} {n / base_n:8.2f} {t / base_t:8.2f} "
              f"{sum(x[2] for x in r):6d} {sum(x[3] for x in r):8d}")


if __name__ == "__main__":
    main()
