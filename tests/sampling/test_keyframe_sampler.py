"""The MCTS generator as the keyframe sampler the solvers call (``--option warm_start=FILE``
with a Tree-warm file): valid samples for the keyframe NLPs of the file's family, nothing for
any other NLP, another sample for another seed."""

import json

import numpy as np
import pytest

from conftest import PICK_PLACE_PLAN
from ftamp import api
from ftamp.errors import InputError
from ftamp.pntc import build_graph
from ftamp.pntc.relax import keyframes_nlp
from ftamp.sampling import GenerateConfig, UCTPolicy, generate_solutions
from ftamp.sampling.keyframe_sampler import MCTSKeyframeSampler
from ftamp.solvers.warm_start import load_warm_start, warm_start_kind

TOL = GenerateConfig().sampler.nlp.tol


@pytest.fixture(scope="module")
def tree_file(tmp_path_factory, pick_place):
    policy = UCTPolicy()
    generate_solutions(pick_place, policy, GenerateConfig(budget_s=120.0, max_rollouts=12), seed=0)
    return policy.export("pick_place/seed0").save(tmp_path_factory.mktemp("warm") / "pp.warm.json")


@pytest.fixture(scope="module")
def domain():
    from ftamp.benchmarks import named_problem
    from ftamp.pntc.from_problem import domain_from_problem
    return domain_from_problem(named_problem("pick_place"))


def test_the_kind_is_told_by_the_file(tree_file, tmp_path):
    assert warm_start_kind(str(tree_file)) == "mcts"
    model = tmp_path / "m.npz"
    model.write_bytes(b"PK\x03\x04")
    assert warm_start_kind(str(model)) == "dgcs"
    assert isinstance(load_warm_start(str(tree_file)), MCTSKeyframeSampler)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(InputError) as e:
        load_warm_start(str(other))
    assert e.value.field == "format"


def test_valid_samples_for_the_familys_keyframe_nlp_only(tree_file, domain, pick_place):
    bound = load_warm_start(str(tree_file)).bind(domain)
    kf = keyframes_nlp(build_graph(domain, PICK_PLACE_PLAN.split(";")))
    a = bound.starts(kf, 3, seed=0)
    assert a is not None and len(a) == 1 and set(a[0]) == set(kf.keys)
    # a full keyframe solution: every factor of the keyframe NLP holds
    values = {k: a[0][k] for k in pick_place.nlp.keys}
    assert pick_place.check(values, TOL).ok
    b = bound.starts(kf, 3, seed=0)
    assert all(np.array_equal(a[0][k], b[0][k]) for k in kf.keys)       # same seed, same sample
    c = bound.starts(kf, 3, seed=1)
    assert not np.array_equal(a[0]["Q_1"], c[0]["Q_1"])                 # another seed, another
    # not the family's graph: a subgraph, or a caller with its own start
    assert bound.starts(kf.subgraph(kf.factors[:4]), 3, seed=0) is None
    assert bound.starts(kf, 3, seed=0, init={k: a[0][k] for k in kf.keys}) is None
    assert bound.matched == 3 and bound.returned == 3


def test_a_solver_takes_its_keyframes_from_the_sampler(tree_file):
    sol = api.solve("pick_place", plan=PICK_PLACE_PLAN.split(";"), trajectory=False, seed=0,
                    time_limit=60, options={"warm_start": str(tree_file)})
    assert sol.solved and api.validate("pick_place", sol).ok
    assert sol.stats["warm_matched"] >= 1 and sol.stats["warm_solved"] >= 1
    # another problem's plans never match: random starts, as without the option
    other = api.solve("two_robot_stack", trajectory=False, seed=0, time_limit=60,
                      options={"warm_start": str(tree_file)})
    assert other.solved and other.stats["warm_matched"] == 0


def test_sample_saves_and_loads_a_tree(tmp_path, capsys):
    from ftamp.cli import EXIT_BAD_INPUT, EXIT_SOLVED, main

    f = tmp_path / "pp.warm.json"
    code = main(["sample", "pick_place", "--plan", PICK_PLACE_PLAN, "--n", "2", "--time-limit",
                 "30", "-q", "--save-warm-start", str(f)])
    assert code == EXIT_SOLVED and json.loads(f.read_text())["format"] == "ftamp-mcts-warmstart"
    run = api.sample("pick_place", PICK_PLACE_PLAN, n=2, time_limit=30, warm_start=f)
    assert len(run.solutions) == 2 == run.validated
    # a tree of another graph: exit 2 naming both signatures
    doc = json.loads(f.read_text())
    doc["signature"] = "sha256:0000000000000000"
    bad = tmp_path / "bad.warm.json"
    bad.write_text(json.dumps(doc))
    code = main(["sample", "pick_place", "--plan", PICK_PLACE_PLAN, "--n", "1",
                 "--warm-start", str(bad)])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "sha256:0000000000000000" in err
    assert run.tree.signature in err
    # a place the tree cannot be written to: exit 2 before anything runs
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    for target in (tmp_path, blocker / "t.json"):
        code = main(["sample", "pick_place", "--plan", PICK_PLACE_PLAN, "--n", "1",
                     "--save-warm-start", str(target)])
        err = capsys.readouterr().err
        assert code == EXIT_BAD_INPUT and "save_warm_start" in err, err
