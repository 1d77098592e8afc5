"""Conditional sampling operations: a transition's sample satisfies its factors, with the
assigned variables kept fixed; full samples are checked on every factor of the keyframe NLP."""

import numpy as np
import pytest

from ftamp.errors import InputError
from ftamp.nlp import EvalContext, Values
from ftamp.sampling import ConditionalSampler, SamplerConfig, ambient_sample


def _violation(factor, values):
    r, _ = factor.evaluate([values[k] for k in factor.keys], False, EvalContext(False))
    return factor.violation(np.asarray(r))


def test_pick_place_structure(pick_place):
    s = pick_place.structure
    # the compacted keyframe NLP: grasp, pick configuration, placement, place configuration
    assert s.keys == ("B_1", "Q_1", "B_2", "Q_2")
    assert [v.dof for v in s.variables] == [6, 7, 6, 7]
    rows = {f.ftype: f.n_eq for f in s.factors}
    assert rows == {"Grasp": 3, "Collision": 0, "Pose": 3, "Kin": 6}
    g = s.transition_graph()
    assert (s.complete_transitions, g.n_transitions) == (65, 21)
    assert (0, s.full) in g and (0, s.mask(["B_1"])) in g


def test_transition_sample_satisfies_its_factors(pick_place):
    s = pick_place.structure
    cs = ConditionalSampler(pick_place)
    tol = cs.config.nlp.tol
    rng = np.random.default_rng(3)
    # a grasp alone, then the pick configuration conditioned on it and on a placement
    grasp = cs.run(0, s.mask(["B_1"]), Values(), rng)
    assert grasp.success and set(grasp.values) == {"B_1"}
    assert grasp.evaluations > 0 and grasp.time_s > 0 and grasp.status == "feasible"
    for f in cs.subproblem_factors(0, s.mask(["B_1"])):
        assert _violation(f, grasp.values) <= tol
    # IK given a grasp and a placement of a full solution: every success satisfies the factors
    # inside the target, the fixed variables untouched
    full = None
    while full is None:
        op = cs.run(0, s.full, Values(), rng)
        full = op.values if op.success else None
    w = s.mask(["B_1", "B_2"])
    t = w | s.mask(["Q_1"])
    fixed = Values({k: full[k] for k in ("B_1", "B_2")})
    ops = [cs.run(w, t, fixed, rng) for _ in range(4)]
    assert any(o.success for o in ops)
    for o in ops:
        assert o.evaluations > 0
        if not o.success:
            assert o.values is None
            continue
        assert set(o.values) == {"Q_1"}
        merged = fixed.copy().update(o.values)
        factors = cs.subproblem_factors(w, t)
        assert {f.ftype for f in factors} == {"Kin", "Collision"}
        assert max(_violation(f, merged) for f in factors) <= tol
    # the joint solution is a full sample: checked on the uncompacted keyframe NLP
    chk = pick_place.check(full, tol)
    assert chk.ok and chk.max_violation <= tol


def test_check_names_the_violated_factor(pick_place):
    cs = ConditionalSampler(pick_place)
    rng = np.random.default_rng(0)
    full = None
    while full is None:
        op = cs.run(0, pick_place.structure.full, Values(), rng)
        full = op.values if op.success else None
    bad = full.copy()
    bad["B_2"] = bad["B_2"] + np.array([0.0, 0.0, 0.05, 0.0, 0.0, 0.0])  # lifted off the table
    chk = pick_place.check(bad, 1e-4)
    assert not chk.ok and chk.max_violation > 0.01
    assert "B_2" in chk.worst or "place" in chk.worst
    with pytest.raises(InputError, match="needs a value for every variable"):
        pick_place.check(Values({"B_1": full["B_1"]}), 1e-4)


def test_ambient_guess_covers_the_joint_range(pick_place):
    v = pick_place.nlp.variable("Q_1")
    rng = np.random.default_rng(0)
    xs = np.array([ambient_sample(v, rng) for _ in range(400)])
    assert np.all(xs >= v.lower) and np.all(xs <= v.upper)
    # beyond init_center ± init_scale (the solver's own random start) on every joint
    assert np.all(xs.min(axis=0) < v.init_center - v.init_scale)
    assert np.all(xs.max(axis=0) > v.init_center + v.init_scale)
    # unbounded poses: centre ± scale
    b = pick_place.nlp.variable("B_2")
    ys = np.array([ambient_sample(b, rng) for _ in range(200)])
    assert np.all(np.abs(ys - b.init_center) <= b.init_scale)


def test_operation_refuses_misuse(toy):
    s = toy.structure
    cs = ConditionalSampler(toy)
    rng = np.random.default_rng(0)
    with pytest.raises(InputError, match="must add variables"):
        cs.run(s.mask(["a"]), s.mask(["a"]), Values(), rng)
    with pytest.raises(InputError, match="need values"):
        cs.run(s.mask(["a"]), s.full, Values(), rng)
    with pytest.raises(InputError, match="init must be"):
        SamplerConfig(init="everywhere")
