"""Keyframe NLPs of manipulation sequences with real Pandas (the benchmark problems).

Scene (after rai's ``pandasTable.g``): a table 2.3 × 1.24 × 0.1 m, top at z = 0.6 (centre at
z = 0.55); Panda ``A`` based at (−0.4, −0.3, 0.6) and Panda ``B`` at (0.4, −0.3, 0.6), both turned
90° about z (facing +y); blocks 0.06 × 0.15 × 0.09 m, top-grasped along their long (y) axis.

A problem is a sequence of actions; keyframe 0 is the initial state and keyframe k the state at
the end of action k. Variables per keyframe: ``q_<R>_<k>`` (7 joints) per robot and
``b_<o>_<k>`` (pose of object o relative to its parent at k: the table centre, a gripper's
``panda_hand_tcp`` or the supporting block's centre). Factors:

* ``Ref`` on every variable of keyframe 0 (robots at home, blocks at their initial spots);
* ``Kin`` for the object whose parent switches at k (old parent ∘ b_{k−1} = new parent ∘ b_k,
  both chains evaluated at keyframe k), ``Equal(b_{k−1}, b_k)`` for the objects that stay;
* ``TopGrasp`` on ``b_o_k`` while o is held at k; ``PlaceOn`` (+ a goal region where given) when
  o is placed at k;
* per keyframe k ≥ 1: robot–table collisions (links except the base link0 that stands on it),
  robot–object collisions (without the hand and fingers against the object that hand holds at k
  or held at k−1), object–object collisions (without an object and its support at k or k−1).
  Margin 0.01 m. Robot–robot collisions are not modelled.

Random initialisation (``ftamp.nlp.sample_values``): joints uniform in home ± 0.5 rad (within the
limits); object poses uniform in a plausible centre (the spot / the stack / the grasp) ± 0.1 m
and ± 0.5 rad per rotation-vector entry.

The builders are deliberately plain; the PNTC builder will later generate the same graphs from a
plan. ``PROBLEMS = {name: builder}``; each builder returns a :class:`~ftamp.nlp.FactoredNLP`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin

from ftamp.constraints import Body, Collision, Const, Kin, PlaceOn, PoseVar, RobotFrame, TopGrasp
from ftamp.geometry.shapes import Box
from ftamp.nlp import Equal, FactoredNLP, LinearIneq, Ref, Variable, VarType
from ftamp.robots import panda

__all__ = ["PROBLEMS", "TABLE_SIZE", "TABLE_CENTER", "BLOCK_SIZE", "BASES", "Action",
           "KeyframeSpec", "build_keyframe_nlp", "robots", "pick", "pick_place", "handover",
           "tower6"]

TABLE_SIZE = (2.3, 1.24, 0.1)
TABLE_CENTER = np.array([0.0, 0.0, 0.55])
BLOCK_SIZE = (0.06, 0.15, 0.09)
#: robot name -> base position (all turned 90° about z)
BASES = {"A": np.array([-0.4, -0.3, 0.6]), "B": np.array([0.4, -0.3, 0.6])}
HAND_BODIES = frozenset({"panda_hand", "panda_leftfinger", "panda_rightfinger"})
MARGIN = 0.01
TCP = "panda_hand_tcp"
Z_ON_TABLE = TABLE_SIZE[2] / 2 + BLOCK_SIZE[2] / 2  # block centre above the table centre


@lru_cache(maxsize=None)
def _robot(name: str):
    return panda(name, pin.SE3(pin.exp3(np.array([0.0, 0.0, np.pi / 2])), BASES[name]))


def robots(names: Sequence[str] = ("A", "B")) -> dict:
    """The Panda models of the scene (cached)."""
    return {n: _robot(n) for n in names}


@dataclass(frozen=True)
class Action:
    """``pick`` (obj from its support into ``robot``'s gripper), ``place`` (obj from ``robot``
    onto ``target``: 'table' or a block), ``handover`` (obj from ``robot`` to robot ``target``).
    ``goal``: optional (x_lo, x_hi, y_lo, y_hi) region of the placed object's centre in the
    support frame."""

    kind: str
    obj: str
    robot: str
    target: str = ""
    goal: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class KeyframeSpec:
    name: str
    robots: tuple[str, ...]
    objects: dict = field(default_factory=dict)  #: object -> initial [x, y, yaw] on the table
    actions: tuple[Action, ...] = ()


def _grasp_center() -> np.ndarray:
    # object in the tcp frame: flipped (rotation π about x), centre depth 0.045 − 0.02 below tcp
    return np.array([0.0, 0.0, BLOCK_SIZE[2] / 2 - 0.02, np.pi, 0.0, 0.0])


def build_keyframe_nlp(spec: KeyframeSpec) -> FactoredNLP:
    """The keyframe NLP of ``spec`` (see the module docstring for its factors)."""
    R = robots(spec.robots)
    objs = list(spec.objects)
    K = len(spec.actions)
    table = Const(np.eye(3), TABLE_CENTER.copy(), "table")
    table_body = Body((table,), Box(TABLE_SIZE), "table")
    # parent of every object at every keyframe, and where it rests on the table
    parent = [{o: "table" for o in objs}]
    spot = {o: np.array([x, y]) for o, (x, y, _) in spec.objects.items()}
    for a in spec.actions:
        p = dict(parent[-1])
        if a.kind == "pick":
            p[a.obj] = a.robot
        elif a.kind in ("place", "handover"):
            p[a.obj] = a.target
        else:
            raise ValueError(f"unknown action kind {a.kind!r}")
        parent.append(p)

    nlp = FactoredNLP(name=spec.name)
    qk = lambda r, k: f"q_{r}_{k}"  # noqa: E731
    bk = lambda o, k: f"b_{o}_{k}"  # noqa: E731
    for k in range(K + 1):
        if k > 0:
            a = spec.actions[k - 1]
            if a.kind == "place" and a.target == "table" and a.goal is not None:
                spot[a.obj] = np.array([(a.goal[0] + a.goal[1]) / 2, (a.goal[2] + a.goal[3]) / 2])
        for r, rob in R.items():
            nlp.add_variable(Variable(qk(r, k), rob.nq, VarType.ROBOT_CONF, r, k, rob.lower,
                                      rob.upper, init_center=rob.home, init_scale=0.5))
        for o in objs:
            par = parent[k][o]
            if par == "table":
                c = np.array([*spot[o], Z_ON_TABLE, 0.0, 0.0, 0.0])
            elif par in R:
                c = _grasp_center()
            else:
                c = np.array([0.0, 0.0, BLOCK_SIZE[2], 0.0, 0.0, 0.0])
            nlp.add_variable(Variable(bk(o, k), 6, VarType.OBJECT_POSE, o, k, init_center=c,
                                      init_scale=[0.1, 0.1, 0.1, 0.5, 0.5, 0.5],
                                      rotvec_slices=((3, 6),)))

    def chain_of(entity: str, k: int) -> tuple:
        """World chain of the frame of ``entity`` at keyframe k (table centre / tcp / block)."""
        if entity == "table":
            return (table,)
        if entity in R:
            return (RobotFrame(R[entity], qk(entity, k), TCP),)
        return chain_of(parent[k][entity], k) + (PoseVar(bk(entity, k)),)

    def robot_bodies(r: str, k: int, skip=frozenset()) -> list[Body]:
        return [Body((RobotFrame(R[r], qk(r, k), f"collision/{b.name}"),), b.shape, b.name)
                for b in R[r].collision_bodies if b.name not in skip]

    # keyframe 0: the initial state
    for r, rob in R.items():
        nlp.add_factor(Ref(qk(r, 0), rob.home))
    for o, (x, y, yaw) in spec.objects.items():
        nlp.add_factor(Ref(bk(o, 0), [x, y, Z_ON_TABLE, 0.0, 0.0, yaw]))

    size = {o: BLOCK_SIZE for o in objs}
    for k in range(1, K + 1):
        a = spec.actions[k - 1]
        for o in objs:
            if o == a.obj:
                old = chain_of(parent[k - 1][o], k) + (PoseVar(bk(o, k - 1)),)
                new = chain_of(parent[k][o], k) + (PoseVar(bk(o, k)),)
                nlp.add_factor(Kin(old, new, variant=a.kind, entities=(o, a.robot, a.target),
                                   name=f"Kin[{a.kind}]({o},{k})"))
            else:
                nlp.add_factor(Equal(bk(o, k - 1), bk(o, k), 6, name=f"Equal({o},{k})"))
            if parent[k][o] in R:
                nlp.add_factor(TopGrasp(bk(o, k), size[o], axis="y", entity=o,
                                        name=f"Grasp({o},{k})"))
        if a.kind == "place":
            sup = TABLE_SIZE if a.target == "table" else size[a.target]
            inset = 0.1 if a.target == "table" else 0.02
            nlp.add_factor(PlaceOn(bk(a.obj, k), size[a.obj], sup, inset=inset, entity=a.obj,
                                   support=a.target, name=f"PlaceOn({a.obj},{a.target},{k})"))
            if a.goal is not None:
                x0, x1, y0, y1 = a.goal
                A6 = np.zeros((4, 6))
                A6[0, 0], A6[1, 0], A6[2, 1], A6[3, 1] = 1, -1, 1, -1
                nlp.add_factor(LinearIneq(bk(a.obj, k), A6, [x1, -x0, y1, -y0],
                                          name=f"Goal({a.obj},{k})"))
        # collisions at keyframe k
        for r in R:
            nlp.add_factor(Collision(robot_bodies(r, k, frozenset({"panda_link0"})), [table_body],
                                     margin=MARGIN, entities=(r, "table"), name=f"Coll({r},table,{k})"))
            for o in objs:
                holds = parent[k][o] == r or parent[k - 1][o] == r
                ob = Body(chain_of(o, k), Box(size[o]), o)
                nlp.add_factor(Collision(robot_bodies(r, k, HAND_BODIES if holds else frozenset()),
                                         [ob], margin=MARGIN, entities=(r, o),
                                         name=f"Coll({r},{o},{k})"))
        for i, o1 in enumerate(objs):
            for o2 in objs[i + 1:]:
                if o2 in (parent[k][o1], parent[k - 1][o1]) or o1 in (parent[k][o2], parent[k - 1][o2]):
                    continue
                nlp.add_factor(Collision([Body(chain_of(o1, k), Box(size[o1]), o1)],
                                         [Body(chain_of(o2, k), Box(size[o2]), o2)], margin=MARGIN,
                                         entities=(o1, o2), name=f"Coll({o1},{o2},{k})"))
    return nlp


def pick() -> FactoredNLP:
    """(a) Panda A picks block b1 from the table (2 keyframes)."""
    return build_keyframe_nlp(KeyframeSpec("pick", ("A",), {"b1": (-0.3, 0.1, 0.3)},
                                           (Action("pick", "b1", "A"),)))


def pick_place() -> FactoredNLP:
    """(b) Panda A picks block b1 and places it at another spot of the table (3 keyframes)."""
    goal = (-0.58, -0.52, 0.12, 0.18)
    return build_keyframe_nlp(KeyframeSpec("pick_place", ("A",), {"b1": (-0.3, 0.1, 0.3)},
                                           (Action("pick", "b1", "A"),
                                            Action("place", "b1", "A", "table", goal))))


def handover() -> FactoredNLP:
    """(c) A picks b1 on the left, hands it over to B, B places it on the right (4 keyframes)."""
    goal = (0.52, 0.58, 0.02, 0.08)
    return build_keyframe_nlp(KeyframeSpec("handover", ("A", "B"), {"b1": (-0.55, 0.05, 0.0)},
                                           (Action("pick", "b1", "A"),
                                            Action("handover", "b1", "A", "B"),
                                            Action("place", "b1", "B", "table", goal))))


#: initial spots of the tower blocks: b1, b3, b5 on A's (left) side, b2, b4, b6 on B's side
TOWER_SPOTS = {"b1": (-0.6, 0.1, 0.0), "b2": (0.6, 0.1, 0.0), "b3": (-0.35, 0.2, 0.5),
               "b4": (0.35, 0.2, -0.5), "b5": (-0.2, 0.0, 0.0), "b6": (0.2, 0.0, 0.0)}


def tower6() -> FactoredNLP:
    """(d) Two Pandas stack 6 blocks into a tower in the middle of the table: 12 actions
    (pick + place per block, robots alternating A, B, A, …), 13 keyframes."""
    acts = []
    below = "table"
    for i, o in enumerate(TOWER_SPOTS):
        r = "A" if i % 2 == 0 else "B"
        acts.append(Action("pick", o, r))
        acts.append(Action("place", o, r, below, (-0.02, 0.02, -0.02, 0.02) if below == "table" else None))
        below = o
    return build_keyframe_nlp(KeyframeSpec("tower6", ("A", "B"), dict(TOWER_SPOTS), tuple(acts)))


PROBLEMS: dict[str, Callable[[], FactoredNLP]] = {
    "pick": pick, "pick_place": pick_place, "handover": handover, "tower6": tower6}


# --- the same keyframe NLPs generated by PNTC from problem files and plans ------------------
# (the graphs the planners actually solve; built from the built-in problems)

TOWER6_PLAN = ("pick block1 W block1_init", "place block1 W goal_mid", "pick block2 W block2_init",
               "pick block4 Q block4_init", "place block4 Q block1", "place block2 W block4",
               "pick block3 W block3_init", "pick block5 Q block5_init", "place block5 Q block2",
               "pick block6 Q block6_init", "place block3 W block5", "place block6 Q block3")
"""A geometrically feasible 12-action plan of ``tower_6`` (found by fnpp_trng, seed 0)."""


def _pntc(problem: str, plan) -> FactoredNLP:
    from ftamp.benchmarks import problem_path
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.pntc.relax import keyframes_nlp
    from ftamp.scene import load_problem

    return keyframes_nlp(build_graph(domain_from_problem(load_problem(problem_path(problem))), list(plan)))


PNTC_PROBLEMS: dict[str, Callable[[], FactoredNLP]] = {
    "pntc_pick": lambda: _pntc("pick_place", ["pick B Q B_init"]),
    "pntc_pick_place": lambda: _pntc("pick_place", ["pick B Q B_init", "place B Q red_table"]),
    "pntc_handover": lambda: _pntc("two_robot_stack", ["pick B Q B_init", "handover B Q W", "place B W A"]),
    "pntc_tower6": lambda: _pntc("tower_6", TOWER6_PLAN),
}
PROBLEMS.update(PNTC_PROBLEMS)
