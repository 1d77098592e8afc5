"""Collision factor evaluation: compiled batch (``Collision.evaluate_many``) vs the per-factor
reference (``Collision._evaluate_many_reference``), on keyframe and trajectory graphs.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/collision_eval.py [--repeat N]

Per graph (the plain graph and its compacted form, which the solver uses): the number of
collision factors / rows, then milliseconds per evaluation (median of N), without and with
Jacobians, of (a) all collision factors alone and (b) the whole ``Assembly.evaluate``, each with
the reference and the compiled path, and the largest difference between the two (residuals and
Jacobians). The first (compiling) call is excluded and reported separately.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from ftamp.benchmarks import problem_path
from ftamp.constraints.collision import Collision
from ftamp.nlp.assembly import Assembly
from ftamp.nlp.compact import BoundFactor, compact
from ftamp.nlp.factor import EvalContext
from ftamp.nlp.solver import sample_values
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem

CASES = (
    ("two_robot_stack", ("pick B Q B_init", "handover B Q W", "place B W A")),
    ("lab_1", ("pick block1 W block1_init", "handover block1 W Q", "place block1 Q goal_left")),
)

_NEW = Collision.__dict__["evaluate_many"]
_REF = Collision.__dict__["_evaluate_many_reference"]


def _use(impl) -> None:
    Collision.evaluate_many = impl


def med(f, n: int) -> float:
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts) * 1e3


def collision_only(nlp):
    """(factors, per-factor args) of the collision factors, unwrapping BoundFactors."""
    vals = sample_values(nlp, np.random.default_rng(0))
    fs, xs = [], []
    for f in nlp.factors:
        args = [vals[k] for k in f.keys]
        if isinstance(f, BoundFactor):
            args = f._args(args)
            f = f.inner
        if isinstance(f, Collision):
            fs.append(f)
            xs.append(args)
    return fs, xs


def max_diff(a, b) -> float:
    d = 0.0
    for (ra, Ja), (rb, Jb) in zip(a, b):
        d = max(d, float(np.max(np.abs(ra - rb))))
        if Ja is not None:
            for x, y in zip(Ja, Jb):
                d = max(d, float(np.max(np.abs(x - y))))
    return d


def run(name: str, nlp, n: int) -> None:
    fs, xs = collision_only(nlp)
    rows = sum(f.dim for f in fs)
    print(f"{name}: {len(fs)} collision factors, {rows} rows, {len(nlp.factors)} factors in all")
    t = time.perf_counter()
    _NEW.__func__(fs, xs, True, EvalContext(True))
    print(f"  first (compiling) call: {(time.perf_counter() - t) * 1e3:.1f} ms")
    asm = Assembly(nlp)
    x = asm.to_vector(sample_values(nlp, np.random.default_rng(0)))
    for jac in (False, True):
        ref = _REF.__func__(fs, xs, jac, EvalContext(jac))
        new = _NEW.__func__(fs, xs, jac, EvalContext(jac))
        diff = max_diff(ref, new)
        t_ref = med(lambda: _REF.__func__(fs, xs, jac, EvalContext(jac)), n)
        t_new = med(lambda: _NEW.__func__(fs, xs, jac, EvalContext(jac)), n)
        _use(_REF)
        e_ref = asm.evaluate(x, jac)
        r_ref = e_ref.r.copy()
        J_ref = None if not jac else (e_ref.J.copy() if asm.dense else e_ref.J.toarray())
        a_ref = med(lambda: asm.evaluate(x, jac), n)
        _use(_NEW)
        e_new = asm.evaluate(x, jac)
        d_asm = float(np.max(np.abs(e_new.r - r_ref)))
        if jac:
            J_new = e_new.J if asm.dense else e_new.J.toarray()
            d_asm = max(d_asm, float(np.max(np.abs(J_new - J_ref))))
        a_new = med(lambda: asm.evaluate(x, jac), n)
        tag = "jac  " if jac else "nojac"
        print(f"  {tag} collisions: ref {t_ref:7.2f} ms  new {t_new:7.2f} ms  x{t_ref / t_new:4.1f}"
              f"   | Assembly.evaluate: ref {a_ref:7.2f} ms  new {a_new:7.2f} ms  x{a_ref / a_new:4.1f}"
              f"   | max diff {max(diff, d_asm):.1e}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    for prob, plan in CASES:
        d = domain_from_problem(load_problem(problem_path(prob)))
        for traj in (False, True):
            g = build_graph(d, list(plan), BuildOptions(trajectories=traj))
            kind = "trajectory" if traj else "keyframes"
            run(f"{prob} {kind}", g.nlp, args.repeat)
            run(f"{prob} {kind} (compacted)", compact(g.nlp).nlp, args.repeat)
    _use(_NEW)


if __name__ == "__main__":
    main()
