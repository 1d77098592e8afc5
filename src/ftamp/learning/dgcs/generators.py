"""Dataset generators of the DGCS scenarios (torch-free; registered in
:data:`ftamp.learning.registry.DATASETS`): ``dgcs_pick_place`` (:func:`pick_place_item`) and
``dgcs_handover`` (:func:`handover_item`, the same with the Handover scene and its 9 variables)
and ``dgcs_assembly`` (:func:`assembly_item`: the Assembly scene, its 14 variables).

``pick_place_item(index, seed, **params)``: the scene of ``seed``
(:func:`~ftamp.learning.dgcs.scenes.sample_pick_place_scene`), refused (``None``) when its
initial state fails :func:`ftamp.api.check`; then the compacted keyframe NLP of the fixed plan is
solved from ``attempts`` random starts with the existing Augmented-Lagrangian solver (the
*sampling sequence* of the data: ``Variable.sample`` starts, solver seeds derived from the item
seed), each solution checked on every factor of the uncompacted keyframe NLP and every bound
(:meth:`~ftamp.sampling.problem.SamplingProblem.check`, tolerance ``tol``), and up to
``n_solutions`` mutually distinct ones kept (``None`` when none is feasible).

Arrays of an item:

``tau`` (4, 64, 128) float32
    the problem-instance image (:func:`~ftamp.learning.dgcs.scenes.render_tau`);
``x`` (26,)
    the first solution: ``B_1`` (6), ``Q_1`` (7), ``B_2`` (6), ``Q_2`` (7) concatenated
    (:data:`PICK_PLACE_KEYS`);
``solutions`` (k, 26)
    every kept solution (k ≤ ``n_solutions``; the reference set of the coverage metrics);
``scene`` (49,)
    the scene as numbers (:meth:`TableScene.to_vector`; Assembly: 56, the stem in an eighth
    row), from which
    :func:`pick_place_sampling_problem` rebuilds the NLP (training's analytic term, evaluation);
``rand`` (2,)
    feasible solutions among the random starts, and the starts made: *Rand*'s single-start
    success on this instance, for free.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ftamp.errors import InputError
from ftamp.learning.dgcs.scenes import (MAX_OBSTACLES, TableScene, assembly_problem_dict,
                                        handover_problem_dict, pick_place_problem_dict,
                                        sample_assembly_scene, sample_handover_scene,
                                        sample_pick_place_scene, scene_from_vector)

__all__ = ["ASSEMBLY_DIMS", "ASSEMBLY_KEYS", "HANDOVER_DIMS", "HANDOVER_KEYS", "PICK_PLACE_DIMS",
           "PICK_PLACE_KEYS", "SCENARIOS", "Scenario", "assembly_item",
           "assembly_sampling_problem", "flatten", "handover_item", "handover_sampling_problem",
           "pick_place_item", "pick_place_sampling_problem", "robot_layout", "same_layout",
           "scenario_of", "scene_from_vector",
           "solve_from", "unflatten"]

#: the variables of the Pick and Place keyframe NLP (compacted), in the order of ``x``
PICK_PLACE_KEYS = ("B_1", "Q_1", "B_2", "Q_2")
PICK_PLACE_DIMS = (6, 7, 6, 7)
#: the item layout's schema id (registry signature)
PICK_PLACE_SIGNATURE = "dgcs_pick_place/v1"
#: the variables of the Handover keyframe NLP (compacted), in the order of ``x`` (60 values)
HANDOVER_KEYS = ("B_1", "Q_1", "W_1", "B_2", "Q_2", "W_2", "B_3", "Q_3", "W_3")
HANDOVER_DIMS = (6, 7, 7, 6, 7, 7, 6, 7, 7)
HANDOVER_SIGNATURE = "dgcs_handover/v1"
#: the variables of the Assembly keyframe NLP (compacted), in the order of ``x`` (124 values):
#: the mobile Pandas at step 0 (base and arm; the base is each robot's base at every step), then
#: per keyframe the object variable that step introduces and both configurations
ASSEMBLY_KEYS = ("Q_0", "W_0", "A_1", "Q_1", "W_1", "B_2", "Q_2", "W_2", "A_3", "Q_3", "W_3",
                 "B_4", "Q_4", "W_4")
ASSEMBLY_DIMS = (10, 10, 6, 10, 10, 6, 10, 10, 6, 10, 10, 6, 10, 10)
ASSEMBLY_SIGNATURE = "dgcs_assembly/v1"


def _sampling_problem(problem: dict, name: str, keys: tuple[str, ...], *,
                      free_start: bool = False, extra=None):
    """The compacted keyframe NLP of ``problem``'s fixed plan (``None`` when its initial state
    fails :func:`ftamp.api.check`): PNTC's graph of the plan, or with ``free_start`` of the
    plan's state sequence built unanchored (the robots' configurations at step 0 free: no Ref
    to ``q_init``); its keyframes, with ``extra(nlp, prob)``'s factors added before
    compaction."""
    from ftamp import api
    from ftamp.sampling.problem import SamplingProblem
    from ftamp.scene import problem_from_dict

    prob = problem_from_dict(problem, source=f"<{name}>")
    if not api.check(prob).ok:
        return None
    domain = api._domain(prob)
    if not free_start and extra is None:
        sp = SamplingProblem.from_plan(domain, prob.plan, name=name)
    else:
        from ftamp.pntc import build_graph, build_partial_graph
        from ftamp.pntc.relax import keyframes_nlp

        states = domain.state_sequence(list(prob.plan))
        graph = build_partial_graph(domain, states) if free_start else build_graph(domain, states)
        nlp = keyframes_nlp(graph)
        for f in (extra(nlp, prob) if extra is not None else ()):
            nlp.add_factor(f)
        sp = SamplingProblem.from_nlp(nlp, name=name)
    if tuple(sp.nlp.keys) != keys:   # the layout every model of the scenario uses
        raise AssertionError(f"unexpected keyframe variables {sp.nlp.keys}")
    return sp


def pick_place_sampling_problem(scene: TableScene):
    """The :class:`~ftamp.sampling.problem.SamplingProblem` of a Pick and Place scene's fixed
    plan, or ``None`` when its initial state fails :func:`ftamp.api.check`."""
    return _sampling_problem(pick_place_problem_dict(scene), "dgcs_pick_place", PICK_PLACE_KEYS)


def handover_sampling_problem(scene: TableScene):
    """As :func:`pick_place_sampling_problem` for a Handover scene."""
    return _sampling_problem(handover_problem_dict(scene), "dgcs_handover", HANDOVER_KEYS)


#: the T joint's gap: the stem's end face this far from the bar's side face, 1 mm beyond the
#: problem's collision margin (the Collision factor between the two blocks keeps that margin)
ASSEMBLY_GAP_EXTRA = 0.001


def _t_joint(nlp, prob):
    """Assembly's T joint: A (the bar) and B (the stem) on the goal pad at the last keyframe."""
    from ftamp.constraints.relpose import TJoint

    size = {o.name: o.size for o in prob.objects}
    k = len(prob.plan)
    gap = prob.settings.collision_margin + ASSEMBLY_GAP_EXTRA
    return [TJoint(f"A_{k}", f"B_{k}", size["A"], size["B"], gap, ("A", "B"),
                   name=f"RelPose(T: A_{k}, B_{k})")]


def assembly_sampling_problem(scene: TableScene):
    """The :class:`~ftamp.sampling.problem.SamplingProblem` of an Assembly scene: PNTC's
    keyframe graph of its plan with the mobile bases' start free (so each base is one free
    3-DOF variable, tied across the keyframes by BaseFixed: the thesis' r_q, r_w) and the T
    joint between A and B at the last keyframe; ``None`` when the initial state fails
    :func:`ftamp.api.check`."""
    return _sampling_problem(assembly_problem_dict(scene), "dgcs_assembly", ASSEMBLY_KEYS,
                             free_start=True, extra=_t_joint)


@dataclass(frozen=True)
class Scenario:
    """A DGCS scenario as the models see it: its dataset name and signature, the keyframe
    variables in the order of ``x`` with their sizes, and the builder of an instance's NLP."""

    name: str
    signature: str
    keys: tuple[str, ...]
    dims: tuple[int, ...]
    sampling_problem: Callable
    #: ``rng -> TableScene``: a random instance (the dataset's scene sampler)
    sample_scene: Callable
    #: ``TableScene -> dict``: its problem (the file schema)
    problem_dict: Callable

    @functools.cache
    def reference(self):
        """(scene, sampling problem) of the first valid instance of seeds 0, 1, … (what
        :meth:`graph_signature` and :meth:`robot_layout` describe); built once."""
        for seed in range(100):
            scene = self.sample_scene(np.random.default_rng(seed))
            sp = self.sampling_problem(scene)
            if sp is not None:
                return scene, sp
        raise AssertionError(f"{self.name}: no valid instance in seeds 0..99")  # pragma: no cover

    def graph_signature(self) -> str:
        """The assignment-structure signature of the scenario's compacted keyframe NLP
        (:meth:`ftamp.sampling.structure.AssignmentStructure.signature`): every instance has
        the same one (its obstacles are one Collision factor per keyframe and body set,
        whatever their number)."""
        return self.reference()[1].structure.signature()

    def robot_layout(self) -> dict[str, tuple[int, np.ndarray]]:
        """Per robot: its joint count and base pose (world 4×4), the same in every instance."""
        from ftamp import api
        from ftamp.scene import problem_from_dict

        dom = api._domain(problem_from_dict(self.problem_dict(self.reference()[0]),
                                            source=f"<{self.name}>"))
        return robot_layout(dom.world)

    def unflatten(self, x: np.ndarray) -> dict[str, np.ndarray]:
        return unflatten(x, self.keys, self.dims)

    def flatten(self, values) -> np.ndarray:
        return flatten(values, self.keys)


#: the scenarios by dataset name
SCENARIOS = {
    "dgcs_pick_place": Scenario("dgcs_pick_place", PICK_PLACE_SIGNATURE, PICK_PLACE_KEYS,
                                PICK_PLACE_DIMS, pick_place_sampling_problem,
                                sample_pick_place_scene, pick_place_problem_dict),
    "dgcs_handover": Scenario("dgcs_handover", HANDOVER_SIGNATURE, HANDOVER_KEYS, HANDOVER_DIMS,
                              handover_sampling_problem, sample_handover_scene,
                              handover_problem_dict),
    "dgcs_assembly": Scenario("dgcs_assembly", ASSEMBLY_SIGNATURE, ASSEMBLY_KEYS, ASSEMBLY_DIMS,
                              assembly_sampling_problem, sample_assembly_scene,
                              assembly_problem_dict),
}


def robot_layout(world) -> dict[str, tuple[int, np.ndarray]]:
    """Per robot of a :class:`ftamp.pntc.world.World`: its joint count and base pose (4×4)."""
    return {n: (int(r.nq), np.asarray(r.model.base_pose.homogeneous, dtype=float))
            for n, r in world.robots.items()}


def same_layout(a: dict, b: dict, tol: float = 1e-4) -> bool:
    """Whether two :func:`robot_layout` s have the same robots, joint counts and bases."""
    return set(a) == set(b) and all(a[n][0] == b[n][0] and np.allclose(a[n][1], b[n][1], atol=tol)
                                    for n in a)


def scenario_of(name: str | None = None, *, signature: str | None = None) -> Scenario:
    """The scenario of a dataset name or of a signature; :class:`~ftamp.errors.InputError`
    listing the known ones otherwise."""
    for sc in SCENARIOS.values():
        if sc.name == name or (signature is not None and sc.signature == signature):
            return sc
    raise InputError(f"not a DGCS scenario (known: {', '.join(SCENARIOS)})",
                     field="signature" if name is None else "dataset",
                     value=signature if name is None else name, has_value=True)


def flatten(values, keys=PICK_PLACE_KEYS) -> np.ndarray:
    """A solution's values as one vector in ``keys`` order."""
    return np.concatenate([np.asarray(values[k], dtype=float) for k in keys])


def unflatten(x: np.ndarray, keys=PICK_PLACE_KEYS, dims=PICK_PLACE_DIMS) -> dict[str, np.ndarray]:
    """Inverse of :func:`flatten`."""
    out, i = {}, 0
    for k, d in zip(keys, dims):
        out[k] = np.asarray(x[i:i + d], dtype=float)
        i += d
    return out


def solve_from(sp, init, seed: int, config=None):
    """One AL solve of the keyframe NLP from ``init`` (``None``: a random start of ``seed``);
    ``(feasible and checked, result)``."""
    from ftamp.nlp.solver import ALConfig, AugmentedLagrangian

    cfg = config or ALConfig()
    res = AugmentedLagrangian(cfg).solve(sp.nlp, init=init, seed=seed)
    ok = bool(res.feasible and sp.check({k: res.values[k] for k in sp.nlp.keys},
                                        10 * cfg.tol).ok)
    return ok, res


def _item(seed, sample_scene, sampling_problem, keys, attempts, n_solutions, obstacles_min,
          obstacles_max, tol, distinct):
    """The scene of ``seed`` solved by AL from random starts, as an item (module docstring)."""
    from ftamp.nlp.solver import ALConfig

    lo, hi = int(obstacles_min), int(obstacles_max)
    if not 0 <= lo <= hi <= MAX_OBSTACLES:
        raise InputError(f"the obstacles must satisfy 0 <= obstacles_min <= obstacles_max <= "
                         f"{MAX_OBSTACLES}", field="obstacles_min" if lo < 0 or lo > hi
                         else "obstacles_max", value=[lo, hi])
    rng = np.random.default_rng(seed)
    scene = sample_scene(rng, (lo, hi))
    sp = None if scene is None else sampling_problem(scene)
    if sp is None:
        return None
    cfg = ALConfig(tol=tol / 10)
    sols: list[np.ndarray] = []
    found = 0
    for _ in range(int(attempts)):
        ok, res = solve_from(sp, None, int(rng.integers(0, 2**31 - 1)), cfg)
        if not ok:
            continue
        found += 1
        x = flatten(res.values, keys)
        if len(sols) < n_solutions and all(np.linalg.norm(x - s) > distinct for s in sols):
            sols.append(x)
    if not sols:
        return None
    return {"tau": scene.tau(), "x": sols[0], "solutions": np.stack(sols),
            "scene": scene.to_vector(), "rand": np.array([found, int(attempts)], dtype=np.int64)}


def pick_place_item(index: int, seed: int, *, attempts: int = 8, n_solutions: int = 4,
                    obstacles_min: int = 3, obstacles_max: int = 5, tol: float = 1e-3,
                    distinct: float = 0.05) -> dict[str, np.ndarray] | None:
    """One (instance, diverse solutions) item of ``dgcs_pick_place`` (module docstring)."""
    return _item(seed, sample_pick_place_scene, pick_place_sampling_problem, PICK_PLACE_KEYS,
                 attempts, n_solutions, obstacles_min, obstacles_max, tol, distinct)


def handover_item(index: int, seed: int, *, attempts: int = 4, n_solutions: int = 4,
                  obstacles_min: int = 3, obstacles_max: int = 5, tol: float = 1e-3,
                  distinct: float = 0.05) -> dict[str, np.ndarray] | None:
    """One item of ``dgcs_handover``: as :func:`pick_place_item`, ``x`` of 60 values in
    :data:`HANDOVER_KEYS` order."""
    return _item(seed, sample_handover_scene, handover_sampling_problem, HANDOVER_KEYS,
                 attempts, n_solutions, obstacles_min, obstacles_max, tol, distinct)


def assembly_item(index: int, seed: int, *, attempts: int = 4, n_solutions: int = 4,
                  obstacles_min: int = 3, obstacles_max: int = 5, tol: float = 1e-3,
                  distinct: float = 0.05) -> dict[str, np.ndarray] | None:
    """One item of ``dgcs_assembly``: as :func:`pick_place_item`, ``x`` of 124 values in
    :data:`ASSEMBLY_KEYS` order, ``scene`` of 56 numbers (the stem B in the eighth row)."""
    return _item(seed, sample_assembly_scene, assembly_sampling_problem, ASSEMBLY_KEYS,
                 attempts, n_solutions, obstacles_min, obstacles_max, tol, distinct)
