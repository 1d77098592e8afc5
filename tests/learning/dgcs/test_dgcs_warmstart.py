"""A DGCS model as the solvers' warm start (``--option warm_start=MODEL``): τ of a problem from
its world, the graph match, and a solve that starts from the model's guesses."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from ftamp import api  # noqa: E402
from ftamp.errors import InputError  # noqa: E402
from ftamp.learning.conflicts.proposer import DEFAULT_MODEL as GNN_MODEL  # noqa: E402
from ftamp.learning.datasets import generate, open_dataset  # noqa: E402
from ftamp.learning.dgcs.generators import SCENARIOS  # noqa: E402
from ftamp.learning.dgcs.scenes import (pick_place_problem_dict,  # noqa: E402
                                        sample_pick_place_scene, tau_of_world)
from ftamp.learning.dgcs.train import TrainConfig, train  # noqa: E402
from ftamp.learning.dgcs.warmstart import DGCSWarmStart  # noqa: E402
from ftamp.scene import problem_from_dict  # noqa: E402

TINY = TrainConfig("small", steps=4, batch=8, lr=1e-3, n_critic=1, checkpoint_every=100)
PLAN = ["pick B Q B_init", "place B Q goal"]


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    root = tmp_path_factory.mktemp("dgcs_ws")
    generate("dgcs_pick_place", 3, root / "pp", seed=0, chunk=3, workers=1,
             params={"attempts": 2, "n_solutions": 2})
    out = root / "big.npz"
    train("big_analytic", open_dataset(root / "pp"), out, seed=0, config=TINY)
    return out


def _problem(seed: int):
    return problem_from_dict(pick_place_problem_dict(sample_pick_place_scene(
        np.random.default_rng(seed))), source=f"<scene {seed}>")


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_tau_of_a_scenario_problem_is_its_scene_image(name):
    sc = SCENARIOS[name]
    for seed in range(2):
        scene = sc.sample_scene(np.random.default_rng(seed))
        dom = api._domain(problem_from_dict(sc.problem_dict(scene), source="<scene>"))
        tau = tau_of_world(dom.world, dict(dom.goal))
        ref = scene.tau()
        assert tau.shape == ref.shape
        assert np.array_equal(tau[1:], ref[1:])              # the masks exactly
        assert np.abs(tau[0] - ref[0]).max() < 1e-5          # depth: the file's 6 decimals


def test_a_problem_without_a_table_picture_has_no_tau():
    dom = api._domain(api.load("sample_pick_place"))
    assert tau_of_world(dom.world, dict(dom.goal)) is not None
    assert tau_of_world(dom.world, {}) is None                       # no goal object
    assert tau_of_world(dom.world, {"B": "Q"}) is None               # a goal parent not a surface


def test_the_model_warm_starts_its_graph_and_only_its_graph(model):
    prob = _problem(11)
    runs = [api.solve(prob, plan=PLAN, trajectory=False, seed=s, restarts=2,
                      options={"warm_start": str(model)}) for s in (0, 0, 1)]
    for sol in runs:
        assert sol.solved and api.validate(prob, sol).ok
        assert sol.stats["warm_matched"] >= 1 and sol.stats["warm_starts"] >= 1
    # the same seed, the same guesses and solution
    a, b = runs[0], runs[1]
    assert a.stats["nlp_evaluations"] == b.stats["nlp_evaluations"]
    assert a.keyframes == b.keyframes
    # the built-in pick_place is laid out as the scenario (Q's base, one block B, a pad): the
    # model's graph and robots, so it starts it
    pp = api.solve("pick_place", plan=["pick B Q B_init", "place B Q red_table"],
                   trajectory=False, options={"warm_start": str(model)})
    assert pp.solved and pp.stats["warm_matched"] >= 1
    # the robot 10 cm elsewhere, or another graph: nothing matches, the run is the run without
    # the option
    d = pick_place_problem_dict(sample_pick_place_scene(np.random.default_rng(11)))
    d["robots"][0]["base"]["xyz"][0] += 0.1
    moved = problem_from_dict(d, source="<moved>")
    for prob, plan in ((moved, PLAN), ("two_robot_stack", ["pick B Q B_init",
                                                           "handover B Q W", "place B W A"])):
        other = api.solve(prob, plan=plan, trajectory=False, options={"warm_start": str(model)})
        plain = api.solve(prob, plan=plan, trajectory=False)
        assert other.stats["warm_matched"] == 0 and other.status == plain.status
        assert other.stats["nlp_evaluations"] == plain.stats["nlp_evaluations"]


def test_the_guesses_are_drawn_for_the_problem_and_start_near_its_solutions(model):
    ws = DGCSWarmStart.from_file(model)
    assert ws.graph_signature == SCENARIOS["dgcs_pick_place"].graph_signature()
    prob = _problem(12)
    bound = ws.bind(api._domain(prob))
    sp = SCENARIOS["dgcs_pick_place"].sampling_problem(sample_pick_place_scene(
        np.random.default_rng(12)))
    g1 = bound.starts(sp.original, 4, seed=3)
    g2 = bound.starts(sp.original, 4, seed=3)
    assert len(g1) == 4 and set(g1[0]) == set(SCENARIOS["dgcs_pick_place"].keys)
    assert all(np.array_equal(x[k], y[k]) for x, y in zip(g1, g2) for k in x)
    assert bound.starts(sp.original.subgraph(sp.original.factors[:3]), 4, seed=3) is None


def test_a_model_of_another_kind_is_refused_naming_it():
    with pytest.raises(InputError) as exc:
        api.solve(_problem(11), plan=PLAN, trajectory=False,
                  options={"warm_start": str(GNN_MODEL)})
    assert "conflicts_gnn" in str(exc.value) and str(GNN_MODEL) in str(exc.value)
