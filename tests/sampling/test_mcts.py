"""The MDP and UCT (Algorithm "generate solutions"), the baselines and the warm start."""

import json

import numpy as np
import pytest

from conftest import toy_nlp
from ftamp.errors import InputError
from ftamp.sampling import (GenerateConfig, RandomPolicy, SamplingProblem, UCTPolicy, WarmStart,
                            expert_joint, expert_one_by_one, generate_solutions, one_by_one_order)

#: rollouts, not seconds: same seed, same rollouts, same samples on any machine speed
ROLLOUTS = GenerateConfig(budget_s=120.0, max_rollouts=10)


def _same(a, b):
    return len(a) == len(b) and all(
        x.sequence == y.sequence and all(np.array_equal(x.values[k], y.values[k]) for k in x.values)
        for x, y in zip(a, b))


def test_tree_on_pick_place_returns_valid_diverse_samples(pick_place):
    seen = []
    res = generate_solutions(pick_place, UCTPolicy(), ROLLOUTS, seed=0, progress=seen.append)
    assert res.method == "tree" and res.rollouts == 10 and res.rejected == 0
    assert len(res.samples) >= 1
    assert [d["rollouts"] for d in seen] == list(range(1, 11))
    assert seen[-1]["samples"] == len(res.samples)
    tol = GenerateConfig().sampler.nlp.tol
    for smp in res.samples:
        chk = pick_place.check(smp.values, tol)  # checked again, independently of the run
        assert chk.ok and smp.max_violation <= tol
        assert set(smp.full) == set(pick_place.original.keys)
        assert sorted(k for g in smp.sequence for k in g) == sorted(pick_place.structure.keys)
    # diverse: no two samples share a pick configuration
    qs = [smp.values["Q_1"] for smp in res.samples]
    for i in range(len(qs)):
        for j in range(i):
            assert np.max(np.abs(qs[i] - qs[j])) > 1e-3
    # every operation is accounted for; the overhead is the rest of the wall time
    assert res.compute_s == pytest.approx(sum(o.time_s for o in res.operations))
    assert res.compute_s <= res.wall_s
    # the same seed repeats the run; another seed does not
    again = generate_solutions(pick_place, UCTPolicy(), ROLLOUTS, seed=0)
    assert _same(res.samples, again.samples)
    assert [(o.source, o.target, o.success) for o in res.operations] == \
           [(o.source, o.target, o.success) for o in again.operations]
    other = generate_solutions(pick_place, UCTPolicy(), ROLLOUTS, seed=1)
    assert not _same(res.samples, other.samples)


def test_baselines_on_pick_place(pick_place):
    s = pick_place.structure
    g = s.transition_graph()
    assert one_by_one_order(g) == ["B_1", "B_2", "Q_1", "Q_2"]  # poses first, then the arms
    cfg = GenerateConfig(budget_s=120.0, max_rollouts=3)
    e1 = generate_solutions(pick_place, expert_joint(s), cfg, seed=0, graph=g)
    assert e1.method == "expert1"
    assert {(o.source, o.target) for o in e1.operations} == {(0, s.full)}
    e2 = generate_solutions(pick_place, expert_one_by_one(g), cfg, seed=0, graph=g)
    assert e2.method == "expert2"
    assert all(bin(o.target & ~o.source).count("1") == 1 for o in e2.operations)
    rnd = generate_solutions(pick_place, RandomPolicy(), cfg, seed=0, graph=g)
    assert rnd.method == "rand"
    assert all((o.source, o.target) in g for o in rnd.operations)
    for r in (e1, e2, rnd):
        assert r.rollouts == 3 and r.rejected == 0
        for smp in r.samples:
            assert pick_place.check(smp.values, 1e-4).ok


def test_uct_rewards_and_lambda(toy):
    pol = UCTPolicy(c=1.0)
    res = generate_solutions(toy, pol, GenerateConfig(max_rollouts=30), seed=0)
    assert res.rollouts == 30 and len(res.samples) >= 20
    cfg = GenerateConfig()
    costs = [cfg.seconds_per_operation + cfg.seconds_per_work * o.work for o in res.operations]
    assert costs == [cfg.operation_cost(o) for o in res.operations]
    # ĉ is the compute cost per valid sample, λ = 1/(ĉ+1)
    assert pol.goals == len(res.samples)
    assert pol.c_hat == pytest.approx(sum(costs) / len(res.samples))
    assert pol.lam == pytest.approx(1 / (pol.c_hat + 1))
    root = pol.root
    assert root.m == 30
    assert sum(z.m for z in root.children.values()) == 30
    # Q = (1−λ)·P(goal) − λ·E[cost]: every rollout through a child counted there
    for z in root.children.values():
        assert pol.q(z) == pytest.approx((1 - pol.lam) * z.goal / z.m - pol.lam * z.cost / z.m)
    # every kept transition out of the root was tried (m = 0 has an infinite bound)
    assert set(root.children) == set(pol.graph.successors[0])


def test_warm_start_round_trip_and_refusal(toy, tmp_path, pick_place):
    pol = UCTPolicy()
    generate_solutions(toy, pol, GenerateConfig(max_rollouts=20), seed=0)
    ws = pol.export("toy_0")
    path = ws.save(tmp_path / "toy.json")
    doc = json.loads(path.read_text())
    assert doc["format"] == "ftamp-mcts-warmstart" and doc["version"] == 1
    assert doc["signature"] == toy.structure.signature()
    back = WarmStart.load(path, toy.structure)
    assert back == ws
    # a second instance of the family (another offset: the same graph) averages with the first
    other = SamplingProblem.from_nlp(toy_nlp(offset=(0.0, 0.7)), name="toy")
    pol2 = UCTPolicy()
    generate_solutions(other, pol2, GenerateConfig(max_rollouts=20), seed=1)
    avg = WarmStart.average([ws, pol2.export("toy_1")])
    assert avg.problems == 2 and avg.names == ("toy_0", "toy_1")
    # Tree-warm: each node starts from the file's Q, worth m_equiv visits
    warm = UCTPolicy(warm_start=WarmStart.load(avg.save(tmp_path / "avg.json"), other.structure),
                     m_equiv=4.0)
    warm.reset(other.structure.transition_graph(), np.random.default_rng(0))
    assert warm.name == "tree_warm" and warm.c_hat == pytest.approx(avg.mean_cost)
    first = avg.nodes[0]
    z = warm._node((0, other.structure.mask(first["sequence"][0])))
    assert z.m == 4.0
    lam = warm.lam
    assert warm.q(z) == pytest.approx((1 - lam) * first["goal"] - lam * first["cost"])
    res = generate_solutions(other, warm, GenerateConfig(max_rollouts=5), seed=2)
    assert res.method == "tree_warm" and res.rollouts == 5
    # a file learned on another graph is refused, naming both signatures
    with pytest.raises(InputError) as e:
        WarmStart.load(path, pick_place.structure)
    msg = str(e.value)
    assert toy.structure.signature() in msg and pick_place.structure.signature() in msg
    assert str(path) in msg
    with pytest.raises(InputError, match="learned on graph"):
        generate_solutions(pick_place, UCTPolicy(warm_start=ws), GenerateConfig(max_rollouts=1))


def test_warm_start_file_errors(tmp_path, toy):
    p = tmp_path / "w.json"
    with pytest.raises(InputError, match="warm-start file not found"):
        WarmStart.load(p)
    p.write_text("{not json")
    with pytest.raises(InputError, match="not a JSON file"):
        WarmStart.load(p)
    p.write_text(json.dumps({"format": "something-else", "version": 1}))
    with pytest.raises(InputError, match="not a warm-start file"):
        WarmStart.load(p)
    p.write_text(json.dumps({"format": "ftamp-mcts-warmstart", "version": 99}))
    with pytest.raises(InputError, match="unsupported warm-start version"):
        WarmStart.load(p)
    p.write_text(json.dumps({"format": "ftamp-mcts-warmstart", "version": 1, "signature": "x"}))
    with pytest.raises(InputError, match="malformed warm-start file"):
        WarmStart.load(p)


def test_config_refuses_bad_values(toy):
    with pytest.raises(InputError, match="budget must be"):
        GenerateConfig(budget_s=0)
    with pytest.raises(InputError, match="max_rollouts must be"):
        GenerateConfig(max_rollouts=0)
    with pytest.raises(InputError, match="cost must be"):
        GenerateConfig(cost="money")
    with pytest.raises(InputError, match="seed must be"):
        generate_solutions(toy, seed=-1)
    with pytest.raises(InputError, match="every variable exactly once"):
        generate_solutions(toy, expert_one_by_one(toy.structure.transition_graph(), ["a", "b"]),
                           GenerateConfig(max_rollouts=1))
