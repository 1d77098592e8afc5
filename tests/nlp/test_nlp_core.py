"""Behaviour of the factored-NLP core: graph operations, assembly, solver statuses, compaction."""

import numpy as np
import pytest

from ftamp.errors import InvalidValueError, NLPStructureError
from ftamp.nlp import (ALConfig, Assembly, AugmentedLagrangian, Equal, FactoredNLP, Kind,
                       LinearIneq, NLPStatus, QuadraticCost, Ref, Values, Variable, VarType,
                       check_factor_jacobian, compact, solve)
from ftamp.nlp.factor import Factor


class Circle(Factor):
    """‖x‖² − r² = 0."""

    ftype = "Circle"

    def __init__(self, key, r):
        super().__init__((key,), Kind.EQ, 1)
        self.r = r

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        return np.array([x @ x - self.r ** 2]), ([2 * x[None, :]] if jac else None)


class Dist(Factor):
    """‖a − b‖ ≥ d  as  d − ‖a − b‖ ≤ 0."""

    ftype = "Dist"

    def __init__(self, a, b, d):
        super().__init__((a, b), Kind.INEQ, 1)
        self.d = d

    def evaluate(self, xs, jac, ctx):
        diff = xs[0] - xs[1]
        n = np.linalg.norm(diff)
        # coincident points (a restart clipped both onto one bound): any unit direction is a
        # subgradient
        u = diff / n if n > 1e-12 else np.eye(diff.size)[0]
        J = -u[None, :]
        return np.array([self.d - n]), ([J, -J] if jac else None)


class NaNFactor(Factor):
    ftype = "NaN"

    def __init__(self, key):
        super().__init__((key,), Kind.EQ, 1)

    def evaluate(self, xs, jac, ctx):
        return np.array([np.nan]), ([np.zeros((1, xs[0].size))] if jac else None)


class WrongShape(Factor):
    ftype = "WrongShape"

    def __init__(self, key):
        super().__init__((key,), Kind.EQ, 1)

    def evaluate(self, xs, jac, ctx):
        return np.array([0.0]), ([np.zeros((2, 7))] if jac else None)


def chain(n=4):
    nlp = FactoredNLP(name="chain")
    for i in range(n):
        nlp.add_variable(Variable(f"x{i}", 2, VarType.GENERIC, entity="p", time=i, lower=-3, upper=3))
    nlp.add_factor(Ref("x0", [1.0, 0.0]))
    for i in range(n - 1):
        nlp.add_factor(Dist(f"x{i}", f"x{i+1}", 0.5))
        nlp.add_factor(Circle(f"x{i+1}", 1.0))
    return nlp


def test_graph_queries_and_subgraphs():
    nlp = chain(4)
    assert len(nlp.variables) == 4 and len(nlp) == 7
    assert nlp.neighbours("x1") == {"x0", "x2"}
    sub = nlp.induced(["x0", "x1"])
    assert set(sub.keys) == {"x0", "x1"} and len(sub) == 3  # Ref, Dist, Circle(x1)
    circ = nlp.subgraph(lambda f: f.ftype == "Circle")
    assert set(circ.keys) == {"x1", "x2", "x3"} and len(circ) == 3
    comps = circ.components()
    assert len(comps) == 3 and all(len(c) == 1 for c in comps)
    assert nlp.is_connected()
    g = nlp.to_networkx()
    assert g.number_of_nodes() == 4 + 7
    labels = {d["label"] for _, d in g.nodes(data=True)}
    assert ("v", "generic", "p") in labels and ("f", "Circle") in labels
    # no time index in labels: all four variables share one label
    assert len({d["label"] for n, d in g.nodes(data=True) if n[0] == "v"}) == 1


def test_structure_errors():
    nlp = FactoredNLP([Variable("x", 2)])
    with pytest.raises(NLPStructureError, match="unknown variable key 'y'"):
        nlp.add_factor(Circle("y", 1.0))
    with pytest.raises(NLPStructureError, match="duplicate variable key"):
        nlp.add_variable(Variable("x", 3))
    with pytest.raises(NLPStructureError, match="expects variable sizes"):
        nlp.add_factor(Ref("x", [1.0, 2.0, 3.0]))
    with pytest.raises(NLPStructureError, match="invalid bounds"):
        Variable("z", 2, lower=[1, 1], upper=[0, 0])
    bad = FactoredNLP([Variable("x", 2)])
    bad.add_factor(WrongShape("x"))
    with pytest.raises(NLPStructureError, match=r"Jacobian block for 'x' has shape \(2, 7\), expected \(1, 2\)"):
        solve(bad)


def test_feasible_infeasible_and_violations():
    nlp = chain(4)
    r = solve(nlp, seed=0)
    assert r.status is NLPStatus.FEASIBLE, r
    x = r.values
    for i in range(1, 4):
        assert abs(np.linalg.norm(x[f"x{i}"]) - 1.0) < 1e-3
        assert np.linalg.norm(x[f"x{i}"] - x[f"x{i-1}"]) >= 0.5 - 1e-3
    # make it infeasible: x1 must be on the unit circle and x >= 1.5
    inf = chain(2)
    inf.add_factor(LinearIneq("x1", [[-1.0, 0.0]], [-1.5]))
    r2 = solve(inf, seed=0)
    assert r2.status is NLPStatus.INFEASIBLE, r2
    bad = {inf.factors[i].ftype for i in r2.violated()}
    assert bad & {"Circle", "LinearIneq"}
    assert r2.violations.shape == (len(inf),)


def test_quick_infeasibility_without_costs():
    """No cost rows: one stalled outer iteration after a converged inner solve proves
    infeasibility at any ρ; the older rule (ρ ≥ 10³, three stalls) takes more outer iterations
    and reaches the same verdict and the same violation."""
    inf = chain(2)
    inf.add_factor(LinearIneq("x1", [[-1.0, 0.0]], [-1.5]))
    quick = solve(inf, seed=0)
    slow = solve(inf, seed=0, feasibility_patience=0)
    assert quick.status is slow.status is NLPStatus.INFEASIBLE
    assert quick.outer_iterations < slow.outer_iterations
    assert quick.evaluations < slow.evaluations
    assert quick.max_violation == pytest.approx(slow.max_violation, rel=0.05)
    # with a cost factor the quick rule does not apply
    costly = chain(2)
    costly.add_factor(LinearIneq("x1", [[-1.0, 0.0]], [-1.5]))
    costly.add_factor(QuadraticCost("x1", [0.0, 0.0], 1.0))
    a, b = solve(costly, seed=0), solve(costly, seed=0, feasibility_patience=0)
    assert a.outer_iterations == b.outer_iterations and a.status is b.status


def test_same_seed_same_result_and_restarts():
    nlp = chain(5)
    a, b = solve(nlp, seed=7), solve(nlp, seed=7)
    assert a.values.equals(b.values, tol=0)
    c = solve(nlp, seed=8)
    assert not a.values.equals(c.values, tol=1e-6)
    inf = chain(2)
    inf.add_factor(LinearIneq("x1", [[-1.0, 0.0]], [-1.5]))
    r = solve(inf, seed=0, restarts=3)
    assert r.attempts == 3 and not r.feasible


def test_projection_mode_finds_nearest_point():
    nlp = FactoredNLP([Variable("x", 2, lower=-5, upper=5)])
    nlp.add_factor(Circle("x", 1.0))
    r = solve(nlp, init={"x": [0.3, 0.2]}, x_ref={"x": [2.0, 2.0]}, seed=0)
    assert r.feasible
    np.testing.assert_allclose(r.values["x"], [np.sqrt(0.5)] * 2, atol=1e-3)


def test_bounds_are_respected():
    nlp = FactoredNLP([Variable("x", 2, lower=[0.0, 0.0], upper=[0.5, 2.0])])
    nlp.add_factor(Circle("x", 1.0))
    r = solve(nlp, seed=3)
    assert r.feasible
    assert np.all(r.values["x"] >= -1e-12) and r.values["x"][0] <= 0.5 + 1e-12


def test_numerical_failure_is_a_status():
    nlp = FactoredNLP([Variable("x", 2)])
    nlp.add_factor(NaNFactor("x"))
    r = solve(nlp)
    assert r.status is NLPStatus.NUMERICAL_FAILURE and "NaN" in r.message


def test_nan_initial_value_is_a_typed_error():
    nlp = chain(2)
    with pytest.raises(InvalidValueError, match="x1"):
        solve(nlp, init={"x1": [np.nan, 0.0]})


def test_limits_are_honoured():
    nlp = chain(6)
    r = AugmentedLagrangian(ALConfig(time_limit=0.0)).solve(nlp)
    assert r.status is NLPStatus.TIME_LIMIT
    r = AugmentedLagrangian(ALConfig(max_outer=1, rho0=1e-3)).solve(nlp)
    assert r.status in (NLPStatus.ITERATION_LIMIT, NLPStatus.FEASIBLE)
    assert r.outer_iterations == 1


def test_dense_and_sparse_assembly_agree():
    nlp = chain(5)
    rng = np.random.default_rng(0)
    vals = Values({v.key: rng.normal(size=v.dim) for v in nlp.variables})
    a, b = Assembly(nlp, dense=True), Assembly(nlp, dense=False)
    xa = a.to_vector(vals)
    ea, eb = a.evaluate(xa), b.evaluate(xa)
    np.testing.assert_allclose(ea.r, eb.r)
    np.testing.assert_allclose(ea.J, eb.J.toarray())


def test_compaction_removes_fixed_and_merges_equal():
    nlp = FactoredNLP()
    for k in ("a0", "a1", "a2", "q"):
        nlp.add_variable(Variable(k, 2, lower=-3, upper=3))
    nlp.add_factor(Ref("a0", [1.0, 0.0]))
    nlp.add_factor(Equal("a0", "a1", 2))
    nlp.add_factor(Dist("a1", "q", 0.5))
    nlp.add_factor(Equal("q", "a2", 2))
    nlp.add_factor(Circle("a2", 1.0))
    c = compact(nlp)
    # a0, a1 fixed; q merged into a2 (the representative is the first in variable order)
    assert set(c.nlp.keys) == {"a2"} and c.rep["q"] == "a2"
    assert c.constant_violation == 0.0
    r = solve(c.nlp, seed=0)
    assert r.feasible
    full = c.expand(r.values)
    np.testing.assert_allclose(full["a1"], [1.0, 0.0])
    np.testing.assert_allclose(full["a2"], full["q"])
    # the expanded solution satisfies the original graph
    asm = Assembly(nlp)
    assert asm.factor_violations(asm.evaluate(asm.to_vector(full), jac=False).r).max() < 1e-3
    # contradictory fixed values tied by Equal
    nlp2 = FactoredNLP([Variable("a", 1), Variable("b", 1)])
    nlp2.add_factor(Ref("a", [0.0]))
    nlp2.add_factor(Ref("b", [1.0]))
    nlp2.add_factor(Equal("a", "b", 1))
    assert compact(nlp2).constant_violation == pytest.approx(1.0)


@pytest.mark.parametrize("factor,dims", [
    (Circle("x", 1.0), [2]), (Dist("x", "y", 0.3), [2, 2]), (Equal("x", "y", 2), [2, 2]),
    (Ref("x", [1.0, 2.0]), [2]), (QuadraticCost("x", [1.0, 0.0], 2.0), [2]),
    (LinearIneq("x", [[1.0, 2.0]], [0.5]), [2]),
])
def test_generic_factor_jacobians(factor, dims):
    rng = np.random.default_rng(1)
    xs = [rng.normal(size=d) for d in dims]
    assert check_factor_jacobian(factor, xs).ok(1e-6)


def test_damping_rules():
    """Nielsen's gain-ratio rule: a perfect step divides the damping by 3, a step that gains
    half of what the model predicted keeps it, a useless one doubles it; the threshold rule
    jumps between ÷3 and ×2 at a ratio of 0.25. Both solve; an unknown rule is a typed error."""
    from ftamp.nlp.solver import damping_after_accept

    assert damping_after_accept(1.0, 1.0, "gain_ratio") == pytest.approx(1 / 3)
    assert damping_after_accept(1.0, 3.0, "gain_ratio") == pytest.approx(1 / 3)
    assert damping_after_accept(1.0, 0.5, "gain_ratio") == pytest.approx(1.0)
    assert damping_after_accept(1.0, 0.0, "gain_ratio") == pytest.approx(2.0)
    assert 1.0 < damping_after_accept(1.0, 0.3, "gain_ratio") < 2.0
    assert damping_after_accept(1.0, 0.3, "threshold") == pytest.approx(1 / 3)
    assert damping_after_accept(1.0, 0.2, "threshold") == pytest.approx(2.0)
    assert damping_after_accept(1e-9, 1.0, "gain_ratio") == 1e-9
    nlp = chain(5)
    for rule in ("gain_ratio", "threshold"):
        for seed in range(3):
            assert solve(nlp, seed=seed, damping_update=rule).feasible
    with pytest.raises(InvalidValueError, match="damping_update"):
        ALConfig(damping_update="marquardt")
