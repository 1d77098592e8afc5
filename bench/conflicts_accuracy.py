"""Accuracy of the conflict classifiers (thesis ch. 9, Tables "Classification accuracy" and
"Prediction of infeasible subgraphs"): GNN, MLP and MLP-SEQ trained on one dataset folder,
evaluated on its held-back items and on whole other folders.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/conflicts_accuracy.py \\
        --train out/conflicts/train --test actions=out/conflicts/actions [--size small] \\
        [--seed 0] [--models gnn,mlp,mlp_seq] [--save DIR]

Per model and set: (accuracy on feasible variables, on infeasible variables) in % at
P(in a conflict) ≥ 0.5, and the subgraph pair (found / total, minimal / found): the predicted
subgraphs are the connected components of the graph induced by the variables predicted in a
conflict (hyperedges inside the set connect them); a labelled conflict is *found* when one
component contains all its variables, and a component that contains a labelled conflict is
*minimal* when its variables are exactly one conflict's. The row ``prior`` predicts the
majority class (feasible) everywhere. ``--save DIR`` keeps the model files (DIR/<model>.npz).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from ftamp.learning.conflicts.train import HOLDOUT, accuracy, load, train
from ftamp.learning.datasets import open_dataset


def components(item, predicted: np.ndarray) -> list[set[int]]:
    """Connected components of the variables ``predicted`` (bool per node) through the item's
    hyperedges that lie inside them."""
    nodes = [int(i) for i in np.flatnonzero(predicted)]
    parent = {i: i for i in nodes}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    ptr, en = item["edge_ptr"], item["edge_nodes"]
    for e in range(len(ptr) - 1):
        vs = [int(v) for v in en[ptr[e]:ptr[e + 1]]]
        if all(v in parent for v in vs):
            r = find(vs[0])
            for v in vs[1:]:
                parent[find(v)] = r
    groups: dict[int, set[int]] = {}
    for i in nodes:
        groups.setdefault(find(i), set()).add(i)
    return list(groups.values())


def conflicts_of(item) -> list[set[int]]:
    ptr, cn = item["conf_ptr"], item["conf_nodes"]
    return [set(int(v) for v in cn[ptr[j]:ptr[j + 1]]) for j in range(len(ptr) - 1)]


def subgraph_scores(items, probs) -> dict[str, float]:
    """(found / total, minimal / found) in % over ``items`` with predictions ``probs``."""
    total = found = comp_found = comp_minimal = 0
    for it, p in zip(items, probs):
        comps = components(it, p >= 0.5)
        confs = conflicts_of(it)
        total += len(confs)
        found += sum(any(c <= g for g in comps) for c in confs)
        for g in comps:
            inside = [c for c in confs if c <= g]
            if inside:
                comp_found += 1
                comp_minimal += any(c == g for c in inside)
    return {"found": 100 * found / max(total, 1),
            "minimal": 100 * comp_minimal / max(comp_found, 1)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--train", type=Path, required=True)
    ap.add_argument("--test", action="append", default=[], help="NAME=DIR (repeatable)")
    ap.add_argument("--size", default="small", choices=("small", "full"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--models", default="gnn,mlp,mlp_seq")
    ap.add_argument("--save", type=Path, default=None)
    args = ap.parse_args()
    data = open_dataset(args.train)
    items = [a for _, a in data.items()]
    n_hold = max(1, int(round(HOLDOUT * len(items))))
    sets = {"train (held-back)": items[-n_hold:]}
    for spec in args.test:
        name, _, d = spec.partition("=")
        sets[name] = [a for _, a in open_dataset(d).items()]
    print(f"train: {args.train} ({len(items) - n_hold} items trained on, {n_hold} held back); "
          f"size {args.size}, seed {args.seed}")
    for name, its in sets.items():
        y = np.concatenate([it["y"] for it in its])
        print(f"  {name}: {len(its)} NLPs, {len(y)} variables, {int(y.sum())} in a conflict")
    out_dir = args.save or Path(tempfile.mkdtemp(prefix="conflicts_acc_"))
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = {"prior": {n: [np.zeros(len(it["y"])) for it in its] for n, its in sets.items()}}
    for m in args.models.split(","):
        t0 = time.perf_counter()
        train(m, data, out_dir / f"{m}.npz", seed=args.seed, size=args.size)
        model = load(out_dir / f"{m}.npz")
        rows[m] = {n: model.predict(its) for n, its in sets.items()}
        print(f"  trained {m} in {time.perf_counter() - t0:.1f} s")
    head = "".join(f"{n:>28s}" for n in sets)
    print(f"\naccuracy (feasible, infeasible) %\n{'':10s}{head}")
    for m, per in rows.items():
        cells = []
        for n, its in sets.items():
            a = accuracy(np.concatenate(per[n]), np.concatenate([it["y"] for it in its]))
            cells.append(f"({a['acc_feasible']:5.1f}, {a['acc_infeasible']:5.1f})")
        print(f"{m:10s}" + "".join(f"{c:>28s}" for c in cells))
    print(f"\ninfeasible subgraphs (found / total, minimal / found) %\n{'':10s}{head}")
    for m, per in rows.items():
        if m == "prior":
            continue
        cells = []
        for n, its in sets.items():
            s = subgraph_scores(its, per[n])
            cells.append(f"({s['found']:5.1f}, {s['minimal']:5.1f})")
        print(f"{m:10s}" + "".join(f"{c:>28s}" for c in cells))


if __name__ == "__main__":
    main()
