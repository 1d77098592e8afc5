"""The compiled collision batch gives the same residuals and Jacobians as the per-factor
reference evaluation, alone, batched, through BoundFactor (compacted graphs) and the Assembly."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp.benchmarks import problem_path
from ftamp.constraints.collision import Collision
from ftamp.constraints.collision_batch import CollisionBatch, batch_for
from ftamp.nlp.assembly import Assembly
from ftamp.nlp.compact import BoundFactor, compact
from ftamp.nlp.factor import EvalContext
from ftamp.nlp.solver import sample_values
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem

TOL = 1e-9
PLAN = ["pick B Q B_init", "handover B Q W", "place B W A"]


@pytest.fixture(scope="module")
def domain():
    return domain_from_problem(load_problem(problem_path("two_robot_stack")))


@pytest.fixture(scope="module")
def keyframe_graph(domain):
    return build_graph(domain, PLAN)


@pytest.fixture(scope="module")
def traj_graph(domain):
    return build_graph(domain, PLAN, BuildOptions(trajectories=True))


def _collisions(nlp, vals):
    fs, xs = [], []
    for f in nlp.factors:
        args = [vals[k] for k in f.keys]
        if isinstance(f, BoundFactor):
            args, f = f._args(args), f.inner
        if isinstance(f, Collision):
            fs.append(f)
            xs.append(args)
    return fs, xs


def _assert_same(new, ref):
    assert len(new) == len(ref)
    for (rn, Jn), (rr, Jr) in zip(new, ref):
        assert rn.shape == rr.shape
        np.testing.assert_allclose(rn, rr, rtol=0, atol=TOL)
        if Jr is None:
            assert Jn is None
            continue
        assert len(Jn) == len(Jr)
        for a, b in zip(Jn, Jr):
            assert a.shape == b.shape
            np.testing.assert_allclose(a, b, rtol=0, atol=TOL)


@pytest.mark.parametrize("graph", ["keyframe_graph", "traj_graph"])
@pytest.mark.parametrize("jac", [False, True])
def test_batch_equals_reference(request, graph, jac):
    nlp = request.getfixturevalue(graph).nlp
    for seed in range(3):
        vals = sample_values(nlp, np.random.default_rng(seed))
        fs, xs = _collisions(nlp, vals)
        assert len(fs) > 10
        new = Collision.evaluate_many(fs, xs, jac, EvalContext(jac))
        ref = Collision._evaluate_many_reference(fs, xs, jac, EvalContext(jac))
        _assert_same(new, ref)
        # some rows are near (coal / capsule pass), some culled: both paths are exercised
        lb = np.concatenate([f.margin - o[0] for f, o in zip(fs, new)])
        limit = np.concatenate([np.full(f.dim, f.margin + f.cull) for f in fs])
        assert np.any(lb <= limit) and np.any(lb > limit)


def test_batch_reused_and_sizes_checked(keyframe_graph):
    nlp = keyframe_graph.nlp
    vals = sample_values(nlp, np.random.default_rng(4))
    fs, xs = _collisions(nlp, vals)
    b1, v1 = batch_for(fs, xs)
    b2, _ = batch_for(fs, xs)
    assert b1 is b2 and isinstance(b1, CollisionBatch)
    assert b1.n_rows == sum(f.dim for f in fs)
    assert set(v1) == {k for f in fs for k in f.keys}
    # a subset is a different set of factors: its own batch, the same numbers
    sub = fs[::3]
    b3, _ = batch_for(sub, xs[::3])
    assert b3 is not b1 and b3.n_rows == sum(f.dim for f in sub)
    _assert_same(Collision.evaluate_many(sub, xs[::3], True, EvalContext(True)),
                 Collision._evaluate_many_reference(sub, xs[::3], True, EvalContext(True)))


def test_single_factor_evaluate_and_distances(traj_graph):
    nlp = traj_graph.nlp
    vals = sample_values(nlp, np.random.default_rng(1))
    fs, xs = _collisions(nlp, vals)
    for f, x in list(zip(fs, xs))[::25]:
        for jac in (False, True):
            new = f.evaluate(x, jac, EvalContext(jac))
            ref = f._evaluate_reference(x, jac, EvalContext(jac))
            _assert_same([new], [ref])
        # with no culling, rows are exact signed distances: margin - r
        d = f.distances(dict(zip(f.keys, x)))
        r, _ = f.evaluate(x, False, EvalContext(False))
        near = f.margin - r < f.cull  # rows evaluated exactly (not culled)
        np.testing.assert_allclose((f.margin - r)[near], d[near], atol=1e-6)


def _assembly_matches(nlp, seed, dense=None):
    """The assembly's compiled batches scatter the same numbers as factor-by-factor evaluation
    through the per-factor reference."""
    asm = Assembly(nlp, dense=dense)
    assert asm._direct, "collision factors go through a compiled batch"
    x = asm.to_vector(sample_values(nlp, np.random.default_rng(seed)))
    ev = asm.evaluate(x, True)
    J_new = ev.J.copy() if asm.dense else ev.J.toarray()
    r_new = ev.r.copy()
    np.testing.assert_array_equal(asm.evaluate(x, False).r, r_new)
    ref_asm = Assembly(nlp, dense=dense, batched=False)
    assert not ref_asm._direct and not ref_asm._batched and not ref_asm._unwrapped
    if any(isinstance(f, BoundFactor) for f in nlp.factors):
        assert asm._unwrapped  # compaction wrappers of other factor types are called through
    saved = Collision.__dict__["evaluate_many"]
    try:
        Collision.evaluate_many = Collision.__dict__["_evaluate_many_reference"]
        ev = ref_asm.evaluate(x, True)
        J_ref = ev.J.copy() if asm.dense else ev.J.toarray()
        r_ref = ev.r.copy()
    finally:
        Collision.evaluate_many = saved
    np.testing.assert_allclose(r_new, r_ref, rtol=0, atol=TOL)
    np.testing.assert_allclose(J_new, J_ref, rtol=0, atol=TOL)
    assert np.count_nonzero(J_new) > 0.5 * np.count_nonzero(J_ref)  # not vacuous


@pytest.mark.parametrize("graph", ["keyframe_graph", "traj_graph"])
def test_assembly_plain_and_compacted(request, graph):
    nlp = request.getfixturevalue(graph).nlp
    _assembly_matches(nlp, 0)
    c = compact(nlp).nlp
    assert any(isinstance(f, BoundFactor) and isinstance(f.inner, Collision) for f in c.factors)
    _assembly_matches(c, 1)
    _assembly_matches(c, 2, dense=True)
    _assembly_matches(c, 3, dense=False)


def test_assembly_batch_takes_one_to_one_wrappers_only(keyframe_graph):
    """A compaction wrapper that merges two of a collision factor's variables (its Jacobian
    blocks summed) is evaluated on its own; the rest go through the compiled batch."""
    nlp = keyframe_graph.nlp
    f = next(f for f in nlp.factors if isinstance(f, Collision) and len(f.keys) >= 2
             and nlp.variable(f.keys[0]).dim == nlp.variable(f.keys[1]).dim)
    a, b = f.keys[:2]
    col = [f] + [g for g in nlp.factors if isinstance(g, Collision) and g is not f
                 and b not in g.keys]
    merged = BoundFactor(f, {b: a}, {})
    assert not merged._injective
    from ftamp.nlp import FactoredNLP
    g = FactoredNLP([v for v in nlp.variables if v.key != b], [merged] + col[1:], "merged")
    asm = Assembly(g)
    direct = {i for grp in asm._direct for i in grp.factors}
    assert 0 not in direct and direct == set(range(1, len(col)))
    vals = sample_values(g, np.random.default_rng(0))
    x = asm.to_vector(vals)
    ev = asm.evaluate(x, True)
    ref = Assembly(g, batched=False).evaluate(x, True)
    np.testing.assert_allclose(ev.r, ref.r, rtol=0, atol=TOL)
    Jn = ev.J.toarray() if hasattr(ev.J, "toarray") else ev.J
    Jr = ref.J.toarray() if hasattr(ref.J, "toarray") else ref.J
    np.testing.assert_allclose(Jn, Jr, rtol=0, atol=TOL)


def _central_differences(f, x, h):
    """d r / d x of a factor's compiled residual by central differences, all of its columns
    (the factor's variables side by side, as ``np.hstack`` of its Jacobian blocks)."""
    cols = []
    for j, xj in enumerate(x):
        for c in range(xj.size):
            xp = [v.copy() for v in x]
            xm = [v.copy() for v in x]
            xp[j][c] += h
            xm[j][c] -= h
            rp, _ = f.evaluate(xp, False, EvalContext(False))
            rm, _ = f.evaluate(xm, False, EvalContext(False))
            cols.append((rp - rm) / (2 * h))
    return np.array(cols).T


def _capsule_rows(f) -> np.ndarray:
    """Which rows of ``f`` pair two capsules (the vectorised pass; the others go to coal)."""
    (_, _, ca), (_, _, cb) = f._capsules
    return ca[f.pairs[:, 0]] & cb[f.pairs[:, 1]]


def test_jacobian_matches_finite_differences(keyframe_graph):
    """The compiled Jacobian is the derivative of the compiled residual, on the rows that are
    live: pairs whose exact distance (``distances``, no culling) is at least 1 mm inside
    ``margin + cull``, so that no bound can cull them at the point or at the differences'
    points, through coal (boxes) and through the capsule pass."""
    nlp = keyframe_graph.nlp
    h, tol = 1e-6, 1e-5
    n_live = {"capsule": 0, "coal": 0}
    for seed in range(3):
        vals = sample_values(nlp, np.random.default_rng(seed))
        fs, xs = _collisions(nlp, vals)
        # the Panda's arm links are capsules, its hand and fingers boxes: a factor between two
        # robots has rows of both passes
        for f, x in zip(fs, xs):
            live = f.distances(dict(zip(f.keys, x))) < f.margin + f.cull - 1e-3
            if not live.any():
                continue
            r, Js = f.evaluate(x, True, EvalContext(True))
            J = np.hstack(Js)[live]
            assert np.all(r[live] > -f.cull)            # evaluated exactly, not culled
            scale = np.abs(J).max(axis=1, keepdims=True)  # each row's own scale
            assert np.all(scale > 1e-6)                  # a non-zero Jacobian row to compare
            fd = _central_differences(f, x, h)[live]
            np.testing.assert_allclose(J / scale, fd / scale, rtol=tol, atol=tol,
                                       err_msg=f"{f.name}, seed {seed}")
            cap = _capsule_rows(f)
            n_live["capsule"] += int((live & cap).sum())
            n_live["coal"] += int((live & ~cap).sum())
    assert n_live["capsule"] >= 40 and n_live["coal"] >= 30, n_live  # 53 and 42


def test_compaction_checks_fixed_collisions_without_compiling_batches(traj_graph, monkeypatch):
    """Collision factors that lose every variable to Ref-fixed values are evaluated once, all
    together, when the graph is compacted: the same constant violation as factor-by-factor
    evaluation, and no CollisionBatch compiled (a trajectory graph with fixed waypoints has
    thousands of them, each evaluated once: compiling a batch for each would cost more than
    the evaluation it serves)."""
    from ftamp.constraints import collision_batch
    from ftamp.nlp import FactoredNLP, Ref

    nlp = traj_graph.nlp
    for seed in range(3):
        vals = sample_values(nlp, np.random.default_rng(10 + seed))
        fixed = FactoredNLP(nlp.variables, list(nlp.factors) + [Ref(k, vals[k]) for k in nlp.keys],
                            nlp.name)
        ctx = EvalContext(False)
        expect = max(f.violation(np.asarray(f._evaluate_reference([vals[k] for k in f.keys],
                                                                  False, ctx)[0]))
                     for f in nlp.factors if isinstance(f, Collision))
        built = []
        real = collision_batch.CollisionBatch.__init__
        monkeypatch.setattr(collision_batch.CollisionBatch, "__init__",
                            lambda self, *a, **k: (built.append(1), real(self, *a, **k))[1])
        c = compact(fixed)
        monkeypatch.undo()
        assert not built and len(c.nlp.variables) == 0
        assert c.constant_violation >= expect - 1e-12  # other constant factors may be worse
        assert expect > 0  # random waypoints collide somewhere: the check is not vacuous
        only = FactoredNLP(nlp.variables, [f for f in nlp.factors if isinstance(f, Collision)]
                           + [Ref(k, vals[k]) for k in nlp.keys], nlp.name)
        assert compact(only).constant_violation == pytest.approx(expect, abs=1e-12)


def test_box_bound_is_a_lower_bound():
    """The broad phase's box bound: where positive (only there it can prove a pair apart),
    never above the true (coal) distance of a box and a body inside its bounding sphere; and it
    proves many pairs apart that the bounding spheres do not."""
    import pinocchio as pin

    from ftamp.constraints._capsules import signed_distance_rt, box_bounds
    from ftamp.geometry.shapes import Box, Capsule, bounding_radius

    rng = np.random.default_rng(0)
    box, cap = Box((0.8, 0.5, 0.1)), Capsule(0.2, 0.05)
    N = 300
    PA = rng.uniform(-0.5, 0.5, (N, 3))
    PB = PA + rng.uniform(-1.0, 1.0, (N, 3))
    RA = np.array([pin.exp3(w) for w in rng.normal(size=(N, 3))])
    RB = np.array([pin.exp3(w) for w in rng.normal(size=(N, 3))])
    h = np.tile(box.half_extents, (N, 1))
    r_box, r_cap = bounding_radius(box), bounding_radius(cap)
    yes, no = np.ones(N, bool), np.zeros(N, bool)
    sphere = np.linalg.norm(PB - PA, axis=1) - r_box - r_cap
    for swap in (False, True):
        if swap:  # the box on side B
            bnd = box_bounds(PB, RB, h * 0, no, np.full(N, r_cap), PA, RA, h, yes, np.full(N, r_box))
        else:
            bnd = box_bounds(PA, RA, h, yes, np.full(N, r_box), PB, RB, h * 0, no, np.full(N, r_cap))
        for i in range(N):
            args = ((cap.to_coal(), RB[i], PB[i], box.to_coal(), RA[i], PA[i]) if swap else
                    (box.to_coal(), RA[i], PA[i], cap.to_coal(), RB[i], PB[i]))
            if bnd[i] > 0:
                assert bnd[i] <= signed_distance_rt(*args)[0] + 1e-9
        assert np.all(np.isfinite(bnd))
        assert np.sum((bnd > 0.06) & (sphere <= 0.06)) > N // 20
    both = box_bounds(PA, RA, h, yes, np.full(N, r_box), PB, RB, h, yes, np.full(N, r_box))
    assert np.all(np.isfinite(both))
    assert np.all(box_bounds(PA, RA, h, no, np.zeros(N), PB, RB, h, no, np.zeros(N)) == -np.inf)


def test_rows_proved_apart_are_constant_without_jacobian(traj_graph):
    """A pair proved apart by the broad phase has the row −cull and a zero Jacobian row; rows
    evaluated exactly are ≤ −cull exactly when the pair is at least margin + cull apart."""
    nlp = traj_graph.nlp
    vals = sample_values(nlp, np.random.default_rng(2))
    fs, xs = _collisions(nlp, vals)
    n_far = 0
    for f, x, (r, Js) in zip(fs, xs, Collision.evaluate_many(fs, xs, True, EvalContext(True))):
        d = f.distances(dict(zip(f.keys, x)))
        far = np.isclose(r, -f.cull, rtol=0, atol=1e-15) & (d > f.margin + f.cull)
        n_far += int(far.sum())
        for J in Js:
            assert np.all(J[far] == 0.0)
        exact = ~np.isclose(r, -f.cull, rtol=0, atol=1e-15)
        np.testing.assert_allclose(r[exact], f.margin - d[exact], atol=1e-6)
        assert np.all(r[d > f.margin + f.cull] <= -f.cull + 1e-9)   # apart: inactive
    assert n_far > 100
