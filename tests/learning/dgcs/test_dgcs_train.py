"""DGCS training: the model file, checkpoints and resumption, signature checks, sampling; and
(-m slow) a small model trained on a small generated set beats Rand on held-back instances."""

from __future__ import annotations

import json
import os
import shutil

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from ftamp.cli import main  # noqa: E402
from ftamp.errors import InputError  # noqa: E402
from ftamp.learning.datasets import generate, open_dataset  # noqa: E402
from ftamp.learning.dgcs import train as train_mod  # noqa: E402
from ftamp.learning.dgcs.train import TrainConfig, load_net, train  # noqa: E402
from ftamp.learning.modelfile import load_model, partial_path, save_model  # noqa: E402

TINY = TrainConfig("small", steps=4, batch=8, lr=1e-3, n_critic=1, checkpoint_every=2)


@pytest.fixture(scope="module")
def pp_data(tmp_path_factory):
    out = tmp_path_factory.mktemp("dgcs") / "pp"
    generate("dgcs_pick_place", 3, out, seed=0, chunk=3, workers=1,
             params={"attempts": 2, "n_solutions": 2})
    return open_dataset(out)


def test_training_writes_a_model_file_that_samples(pp_data, tmp_path):
    out = tmp_path / "m.npz"
    metrics = train("structured_analytic", pp_data, out, seed=0, config=TINY)
    assert metrics["step"] == 4 and metrics["instances"] == 3 and "analytic" in metrics
    man, _ = load_model(out, expect_model="structured_analytic",
                            expect_signature="dgcs_pick_place/v1")
    assert man["dataset"] == pp_data.ref() and man["seed"] == 0
    assert man["config"]["keys"] == ["B_1", "Q_1", "B_2", "Q_2"]
    assert not partial_path(out).exists()
    net, _ = load_net(out)
    _, item = next(iter(pp_data))
    x = net.sample(torch.tensor(item["tau"][None]), 5, generator=torch.Generator().manual_seed(0))
    assert x.shape == (1, 5, 26) and torch.isfinite(x).all()


def test_the_diffusion_baseline_trains_and_samples_deterministically(pp_data, tmp_path):
    from ftamp.learning.dgcs.models import DiffusionNet

    paths = [tmp_path / f"d{i}.npz" for i in range(2)]
    for p in paths:
        metrics = train("diffusion", pp_data, p, seed=2, config=TINY)
    assert metrics["step"] == 4 and metrics["updates"] == 8 and "denoising" in metrics
    (net, man), (net2, _) = load_net(paths[0]), load_net(paths[1])
    assert isinstance(net, DiffusionNet) and man["model"] == "diffusion"
    # one denoiser per structured module, each over the module's variables and conditioning
    assert [tuple(p.spec.var + p.spec.cond) for p in net.parts] == [
        ("B_2",), ("B_1", "B_2"), ("Q_1", "B_1"), ("Q_2", "B_1", "B_2")]
    _, item = next(iter(pp_data))
    tau = torch.tensor(item["tau"][None])
    x = net.sample(tau, 5, generator=torch.Generator().manual_seed(0))
    y = net2.sample(tau, 5, generator=torch.Generator().manual_seed(0))
    assert x.shape == (1, 5, 26) and torch.isfinite(x).all() and torch.equal(x, y)


@pytest.mark.slow
def test_the_same_seed_trains_the_same_model(pp_data, tmp_path):
    for name in ("a", "b"):
        train("big_analytic", pp_data, tmp_path / f"{name}.npz", seed=3, config=TINY)
    _, a = load_model(tmp_path / "a.npz")
    _, b = load_model(tmp_path / "b.npz")
    assert set(a) == set(b) and all(np.array_equal(a[k], b[k]) for k in a)


def test_an_interrupted_training_keeps_its_checkpoint_and_resumes(pp_data, tmp_path,
                                                                 monkeypatch):
    out = tmp_path / "big.npz"
    real = train_mod.save_model

    def fail_on_final(path, **kw):
        if os.fspath(path) == os.fspath(out):
            raise KeyboardInterrupt
        return real(path, **kw)

    monkeypatch.setattr(train_mod, "save_model", fail_on_final)
    with pytest.raises(KeyboardInterrupt):
        train("big", pp_data, out, seed=1, config=TINY)
    assert not out.exists()
    man, _ = load_model(partial_path(out), expect_model="big")
    assert man["metrics"]["step"] == 2
    monkeypatch.setattr(train_mod, "save_model", real)
    steps = []
    train("big", pp_data, out, seed=1, config=TINY, progress=steps.append)
    assert out.exists() and not partial_path(out).exists()
    # a checkpoint of another seed is not resumed
    save_model(partial_path(out), state={"x": np.ones(1)},
               manifest={"model": "big", "signature": "dgcs_pick_place/v1", "seed": 9,
                         "dataset": pp_data.ref(), "config": {}, "metrics": {"step": 2}})
    assert train("big", pp_data, out, seed=1, config=TINY)["step"] == 4


def test_signatures_are_checked(pp_data, tmp_path, capsys):
    # a model file for another graph signature
    save_model(tmp_path / "other.npz", state={"w": np.ones(2)},
               manifest={"model": "structured", "signature": "dgcs_handover/v1"})
    with pytest.raises(InputError) as exc:
        load_net(tmp_path / "other.npz", expect_signature="dgcs_pick_place/v1")
    assert "'dgcs_handover/v1'" in str(exc.value) and "'dgcs_pick_place/v1'" in str(exc.value)
    # a dataset folder of another scenario: exit 2 naming both signatures, no model file
    other = tmp_path / "other_set"
    shutil.copytree(pp_data.root, other)
    man = json.loads((other / "manifest.json").read_text())
    man["dataset"], man["signature"] = "gnn_train", "gnn_conflicts/v1"
    (other / "manifest.json").write_text(json.dumps(man))
    assert main(["train", "structured", "--data", str(other), "--out",
                 str(tmp_path / "s.npz")]) == 2
    err = capsys.readouterr().err
    assert "'gnn_conflicts/v1'" in err and "'dgcs_pick_place/v1'" in err
    assert not (tmp_path / "s.npz").exists()
    # a folder whose items do not have its scenario's layout
    man["dataset"], man["signature"] = "dgcs_handover", "dgcs_handover/v1"
    (other / "manifest.json").write_text(json.dumps(man))
    assert main(["train", "structured", "--data", str(other), "--out",
                 str(tmp_path / "s.npz")]) == 2
    assert "26 values" in capsys.readouterr().err and not (tmp_path / "s.npz").exists()


@pytest.mark.slow
def test_a_small_model_beats_rand_on_held_back_instances(tmp_path):
    """40 training instances, 300 steps of the small Structured NN + analytic term (the CLI's
    ``--size small``); on 8 held-back instances its seeds' constraint error is well below Rand's,
    they lie nearer the instances' reference solutions, and they still project onto feasible
    solutions (the metrics of ftamp.learning.dgcs.evaluate)."""
    from ftamp.learning.dgcs.evaluate import evaluate, model_method, rand_method

    tr, te = tmp_path / "train", tmp_path / "test"
    generate("dgcs_pick_place", 40, tr, seed=0, workers=2)
    generate("dgcs_pick_place", 8, te, seed=1, workers=2)
    assert main(["train", "structured_analytic", "--data", str(tr), "--out",
                 str(tmp_path / "sa.npz"), "--size", "small", "--json", "-q"]) == 0
    rows = {r.method: r for r in evaluate(
        {"rand": rand_method, "structured_analytic": model_method(tmp_path / "sa.npz")},
        open_dataset(te), n=5, seed=0)}
    m, r = rows["structured_analytic"], rows["rand"]
    assert m.error < 0.6 * r.error
    assert m.seed_precision < r.seed_precision
    assert m.success >= 0.8


@pytest.mark.slow
def test_handover_models_train_and_sample(tmp_path):
    """The Handover network (nine variables, eight structured modules) trains and samples
    60 values per seed; its file carries the Handover signature."""
    out = tmp_path / "ho"
    generate("dgcs_handover", 2, out, seed=0, chunk=2, workers=1,
             params={"attempts": 2, "n_solutions": 2})
    data = open_dataset(out)
    for name in ("structured_analytic", "big"):
        train(name, data, tmp_path / f"{name}.npz", seed=0, config=TINY)
        net, man = load_net(tmp_path / f"{name}.npz", expect_signature="dgcs_handover/v1")
        _, item = next(iter(data))
        x = net.sample(torch.tensor(item["tau"][None]), 3)
        assert x.shape == (1, 3, 60) and torch.isfinite(x).all()
    assert len(net.parts) == 1 and len(load_net(tmp_path / "structured_analytic.npz")[0].parts) == 8


@pytest.mark.slow
def test_assembly_models_train_and_sample(tmp_path):
    """The Assembly network (14 variables, eleven structured modules) trains with the analytic
    term (the T joint among its factors) and samples 124 values per seed."""
    out = tmp_path / "as"
    generate("dgcs_assembly", 2, out, seed=0, chunk=2, workers=1,
             params={"attempts": 1, "n_solutions": 1})
    data = open_dataset(out)
    for name in ("structured_analytic", "big_analytic"):
        metrics = train(name, data, tmp_path / f"{name}.npz", seed=0, config=TINY)
        assert np.isfinite(metrics["analytic"])
        net, man = load_net(tmp_path / f"{name}.npz", expect_signature="dgcs_assembly/v1")
        _, item = next(iter(data))
        x = net.sample(torch.tensor(item["tau"][None]), 3)
        assert x.shape == (1, 3, 124) and torch.isfinite(x).all()
    assert len(net.parts) == 1 and len(load_net(tmp_path / "structured_analytic.npz")[0].parts) == 11


def test_the_metrics_on_rand_and_rand_data(pp_data):
    from ftamp.learning.dgcs.evaluate import (constraint_error, evaluate, rand_data_method,
                                              rand_method)
    from ftamp.learning.dgcs.generators import pick_place_sampling_problem, scene_from_vector

    _, item = next(iter(pp_data))
    sp = pick_place_sampling_problem(scene_from_vector(item["scene"]))
    assert constraint_error(sp, item["x"]) < 1e-6 < constraint_error(sp, item["x"] + 0.1)
    train_x = np.concatenate([it["solutions"] for _, it in pp_data])
    rows = evaluate({"Rand": rand_method, "Rand Data": rand_data_method(train_x)}, pp_data,
                    n=1, seed=0)
    for r in rows:
        assert 0 <= r.success <= 1 and r.trials == 1 and r.error > 0 and r.evaluations > 0
        assert r.seed_precision > 0 and r.seed_coverage > 0
        # per instance: 1 trial when its one seed projected, 2 (= n + 1: unsolved) otherwise
        t = r.trials_per_instance
        assert len(t) == len(pp_data) and set(t) <= {1, 2}
        assert r.solved_within(1) == pytest.approx(t.count(1) / len(t))
        assert r.solved_within(1) == pytest.approx(r.success)
    # Rand Data's seeds are solutions (of these instances here): nearer the manifold than Rand's
    assert rows[1].error < rows[0].error
