"""DGCS ablation (thesis ch. 8, table "ablation", on Pick and Place) and warm-start benchmark
(Handover, Assembly: trials to solve): seeds' coverage, precision and error, solutions'
coverage, precision and success, trials, for Rand, Rand Data and trained models, on held-back
instances; plus the network's sampling time against one NLP attempt.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/dgcs_ablation.py --train DIR --test DIR \\
        --models DIR [--n 10] [--seed 0] [--instances K] [--table FILE] [--plots DIR]

DIR (train, test): dataset folders of one scenario (``ftamp dataset dgcs_pick_place``,
``dgcs_handover`` or ``dgcs_assembly``, different seeds);
``--models``: a folder with ``big.npz``, ``big_analytic.npz``, ``structured.npz``,
``structured_analytic.npz``, ``diffusion.npz`` (``ftamp train``); the ones present are scored.
``--plots DIR``: the thesis' two warm-start figures, ``trials.png`` (the histogram of the trials
to solve per instance; "> n": unsolved) and ``cumulative.png`` (the share of instances solved
within k trials), and the per-instance trials as ``trials.json``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

#: the thesis' warm-start figures (ch. 8, "Benchmark": trials to solve, mean ± sd over 200 test
#: instances x 10 repeats, at most 10 trials; its Rand solves about 10 % within 10 trials)
THESIS_TRIALS = {"dgcs_handover": "Rand Data 3.86 ± 1.29, Deep 2.77 ± 1.79",
                 "dgcs_assembly": "Rand Data 3.99 ± 1.44, Deep 2.07 ± 1.38"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--train", type=Path, required=True)
    ap.add_argument("--test", type=Path, required=True)
    ap.add_argument("--models", type=Path, required=True)
    ap.add_argument("--n", type=int, default=10, help="seeds per instance and method")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--table", type=Path, default=None, help="also write the table here")
    ap.add_argument("--plots", type=Path, default=None, help="write the trials figures here")
    ap.add_argument("--instances", type=int, default=0,
                    help="score the first K test instances only (default: all)")
    args = ap.parse_args(argv)

    import numpy as np
    import torch

    torch.set_num_threads(1)
    from ftamp.learning.datasets import open_dataset
    from ftamp.learning.dgcs.evaluate import (TABLE_HEADER, evaluate, model_method,
                                              rand_data_method, rand_method)
    from ftamp.learning.dgcs.generators import scenario_of, scene_from_vector, solve_from
    from ftamp.learning.dgcs.train import MODEL_NAMES, load_net

    test = open_dataset(args.test)
    if args.instances:
        test = _First(test, args.instances)
    scenario = scenario_of(test.manifest.dataset)
    train = open_dataset(args.train, expect=scenario.signature)
    train_x = np.concatenate([np.atleast_2d(it["solutions"]) for _, it in train])
    methods = {"Rand": rand_method, "Rand Data": rand_data_method(train_x)}
    for name in MODEL_NAMES:
        path = args.models / f"{name}.npz"
        if path.is_file():
            load_net(path, expect_signature=scenario.signature)   # refuses another scenario
            methods[name] = model_method(path)
    t0 = time.perf_counter()
    rows = evaluate(methods, test, n=args.n, seed=args.seed,
                    progress=lambda p: sys.stderr.write(
                        f"\r{p['method']}: {p['instance']}/{p['of']}   "))
    sys.stderr.write("\n")
    lines = [TABLE_HEADER] + [r.row() for r in rows]
    if scenario.name in THESIS_TRIALS:
        lines.append("")
        lines.append(f"thesis, trials to solve: {THESIS_TRIALS[scenario.name]} (at most 10 "
                     f"trials; here at most --n = {args.n})")

    # sampling time of the network (10 samples, one instance) against one NLP attempt
    timing = []
    _, item = next(iter(test))
    tau = torch.tensor(item["tau"][None])
    sp = scenario.sampling_problem(scene_from_vector(item["scene"]))
    t = time.perf_counter()
    for s in range(20):
        solve_from(sp, None, s)
    nlp_ms = (time.perf_counter() - t) / 20 * 1e3
    for name in MODEL_NAMES:
        path = args.models / f"{name}.npz"
        if path.is_file():
            net, _ = load_net(path)
            net.sample(tau, 10)
            t = time.perf_counter()
            for _ in range(20):
                net.sample(tau, 10)
            timing.append(f"{name}: 10 samples in {(time.perf_counter() - t) / 20 * 1e3:.1f} ms")
    lines.append("")
    lines.append(f"one NLP attempt (AL from a random start): {nlp_ms:.1f} ms; " + "; ".join(timing))
    lines.append(f"{len(test)} test instances x {args.n} seeds per method; evaluated in "
                 f"{time.perf_counter() - t0:.0f} s")
    if args.plots is not None:
        _plots(rows, args.n, args.plots, f"{scenario.name}, {len(test)} instances x {args.n}")
        lines.append(f"figures: {args.plots}/trials.png, {args.plots}/cumulative.png")
    text = "\n".join(lines)
    print(text)
    if args.table is not None:
        args.table.parent.mkdir(parents=True, exist_ok=True)
        args.table.write_text(text + "\n")
    return 0


class _First:
    """The first ``k`` items of a dataset (its manifest and iteration, no more)."""

    def __init__(self, data, k: int):
        self.data, self.k = data, k
        self.manifest = data.manifest

    def __iter__(self):
        for i, pair in enumerate(self.data):
            if i >= self.k:
                return
            yield pair

    def __len__(self) -> int:
        return min(self.k, len(self.data))


def _plots(rows, n: int, folder: Path, title: str) -> None:
    """trials.png, cumulative.png and trials.json of the rows (their per-instance trials)."""
    import json

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "trials.json").write_text(json.dumps(
        {r.method: list(r.trials_per_instance) for r in rows}, indent=1) + "\n")
    ks = np.arange(1, n + 2)
    width = 0.8 / len(rows)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for i, r in enumerate(rows):
        t = np.asarray(r.trials_per_instance)
        ax.bar(ks + (i - (len(rows) - 1) / 2) * width, [np.mean(t == k) for k in ks], width,
               label=r.method)
    ax.set_xticks(ks, [str(k) for k in ks[:-1]] + [f"> {n}"])
    ax.set_xlabel("trials to the first feasible solution")
    ax.set_ylabel("share of instances")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "trials.png", dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for r in rows:
        ax.step(ks[:-1], [r.solved_within(k) for k in ks[:-1]], where="post", label=r.method)
    ax.set_xlabel("trials k")
    ax.set_ylabel("instances solved within k trials")
    ax.set_ylim(0, 1.02)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(folder / "cumulative.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
