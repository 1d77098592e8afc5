"""The conflict classifiers: a small GNN trained in seconds on a tiny generated dataset beats
the prior classifier on held-back NLPs; model files carry their layout and vocabulary and are
refused when they do not match; the trainers are deterministic in their seed.

The dataset ``data/tiny_train`` (32 NLPs of the gnn_train scenes, cheaper labels) was made with
``ftamp dataset gnn_train --n 32 --seed 1 --out tests/learning/conflicts/data/tiny_train
--workers 1 --param max_conflicts=3 --param nlp_budget=60 --param restarts=2 --param
time_limit=15`` (its jobs.jsonl dropped)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("torch_geometric")

from ftamp.benchmarks import problem_path  # noqa: E402
from ftamp.errors import InputError  # noqa: E402
from ftamp.learning.conflicts.graph import LAYOUT_SIGNATURE  # noqa: E402
from ftamp.learning.conflicts.proposer import GNNProposer  # noqa: E402
from ftamp.learning.conflicts.train import (HOLDOUT, accuracy, load, train_gnn,  # noqa: E402
                                            train_mlp)
from ftamp.learning.datasets import open_dataset  # noqa: E402
from ftamp.learning.modelfile import load_model, save_model  # noqa: E402
from ftamp.pntc.builder import build_graph  # noqa: E402
from ftamp.pntc.from_problem import domain_from_problem  # noqa: E402
from ftamp.pntc.relax import keyframes_nlp  # noqa: E402
from ftamp.scene import load_problem  # noqa: E402

TINY = Path(__file__).resolve().parent / "data" / "tiny_train"


@pytest.fixture(scope="module")
def data():
    return open_dataset(TINY, expect="gnn_conflicts/v1")


@pytest.fixture(scope="module")
def gnn_file(data, tmp_path_factory):
    out = tmp_path_factory.mktemp("models") / "gnn.npz"
    metrics = train_gnn(data, out, seed=0, size="small")
    return out, metrics


def _held(data):
    items = [a for _, a in data.items()]
    n_hold = max(1, int(round(HOLDOUT * len(items))))
    return items[-n_hold:]


def _balanced(m):
    return (m["acc_feasible"] + m["acc_infeasible"]) / 2


def test_tiny_gnn_beats_the_prior_classifier_on_held_back_nlps(data, gnn_file):
    out, metrics = gnn_file
    held = _held(data)
    y = np.concatenate([it["y"] for it in held])
    assert 0 < y.sum() < len(y)                 # both classes occur in the held-back NLPs
    # the prior classifier: the majority class (feasible) everywhere — 50 % balanced accuracy
    prior = accuracy(np.zeros_like(y), y)
    assert (prior["acc_feasible"], prior["acc_infeasible"]) == (100.0, 0.0)
    model = load(out)
    p = np.concatenate(model.predict(held))
    again = accuracy(p, y)
    assert again["acc_infeasible"] == pytest.approx(metrics["acc_infeasible"])
    assert again["acc_feasible"] == pytest.approx(metrics["acc_feasible"])
    assert _balanced(again) >= _balanced(prior) + 15, again
    assert again["acc_infeasible"] >= 50 and again["acc_feasible"] >= 70, again


def test_the_model_file_names_layout_vocabulary_data_and_seed(data, gnn_file):
    out, metrics = gnn_file
    man, state = load_model(out, expect_model="conflicts_gnn", expect_signature=LAYOUT_SIGNATURE)
    assert man["architecture"] == "gnn" and man["seed"] == 0 and man["size"] == "small"
    assert man["dataset"]["content_hash"] == data.content_hash
    assert man["dataset"]["signature"] == "gnn_conflicts/v1"
    names = [t for t, _ in man["vocabulary"]]
    assert "Kin[pick](object_pose,robot_conf,object_pose)" in names and names == sorted(names)
    assert man["metrics"]["held_items"] == len(_held(data))
    assert all(isinstance(v, np.ndarray) for v in state.values())


def _resave(path, man, state, **changes):
    """``man``/``state`` written to ``path`` with ``changes`` in the manifest."""
    other = {k: v for k, v in man.items() if k not in ("format", "version")}
    return save_model(path, state=state, manifest={**other, **changes})


def test_mismatched_model_files_are_refused_naming_both(gnn_file, tmp_path):
    out, _ = gnn_file
    man, state = load_model(out)
    v0 = _resave(tmp_path / "v0.npz", man, state, signature="gnn_conflicts/v0")
    with pytest.raises(InputError, match="gnn_conflicts/v0.*gnn_conflicts/v1"):
        load(v0)
    with pytest.raises(InputError, match="gnn_conflicts/v0.*gnn_conflicts/v1"):
        GNNProposer.from_file(v0)
    vocab = _resave(tmp_path / "vocab.npz", man, state, vocabulary=man["vocabulary"][1:])
    with pytest.raises(InputError, match="vocabulary"):
        load(vocab)
    with pytest.raises(InputError, match="conflicts_gnn"):
        load(out, architecture="mlp")


def test_the_proposer_scores_every_variable_of_a_planner_nlp(gnn_file):
    out, _ = gnn_file
    d = domain_from_problem(load_problem(problem_path("lab_1")))
    g = build_graph(d, ["pick block1 W block1_init", "place block1 W goal_left"])
    kf = keyframes_nlp(g)
    prop = GNNProposer.from_file(out)
    s = prop.scores(g, kf)
    assert set(s) == set(kf.keys) and all(0.0 <= v <= 1.0 for v in s.values())
    assert prop.scores(g, kf) == s and prop.calls == 2


def test_trainers_are_deterministic_in_their_seed(data, tmp_path):
    items = [a for _, a in data.items()][:10]
    a = train_mlp(items, tmp_path / "a.npz", seed=3, size="small")
    b = train_mlp(items, tmp_path / "b.npz", seed=3, size="small")
    assert a == b
    sa, sb = load_model(tmp_path / "a.npz")[1], load_model(tmp_path / "b.npz")[1]
    assert all(np.array_equal(sa[k], sb[k]) for k in sa)
