"""Random manipulation problems and task plans for the conflict datasets (thesis ch. 9,
"Scenario"): Pandas on a table, blocks and larger movable obstacles at random places, and a
random task plan of a given length that builds towers or rearranges blocks.

Everything is a function of one integer seed (:class:`numpy.random.Generator`), so an item of a
dataset is regenerated exactly from its seed (the benchmarks in ``bench/conflicts_*.py`` do that
to re-solve a dataset's NLPs). torch-free.

The scene: a 2.3 × 1.24 m table (top at z = 0.6), ``n_robots`` Pandas on its back edge facing
+y at random x (spread so that their bases are ≥ 0.55 m apart) and random yaw in 90° ± 20°;
``n_blocks`` lab blocks ``b0..`` (0.06 × 0.15 × 0.09 m, random yaw) and ``n_obstacles`` obstacles
``o0..`` (0.07 × 0.07 × 0.2 m boxes: tall, they block grasps and placements nearby) at
random free places on the table, at least 0.12 m from each other and 0.25 m from every base.

The plan: a walk of ``length`` operators of the problem's SAS+ task (pick, place, handover).
Each step picks a random applicable operator with weights that make the plans "interesting":
a place goes on a block (a tower) with probability ``p_tower``, else on the table (a
rearrangement); an object just picked is not put straight back; obstacles are moved less often
than blocks. The walk restarts (next sub-seed) when it gets stuck.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene import Problem, problem_from_dict
from ftamp.solvers.base import SolverConfig
from ftamp.solvers.conflicts import Oracle
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import FNPPOptions

__all__ = ["ProblemSpec", "random_problem", "random_plan", "GeneratedPlan", "generate",
           "planning_problem"]

_TABLE = (2.3, 1.24)
_TABLE_TOP = 0.6
_BLOCK = (0.06, 0.15, 0.09)
_OBSTACLE = (0.07, 0.07, 0.2)


@dataclass(frozen=True)
class ProblemSpec:
    """What a random problem contains and how long its plan is (the datasets' parameters)."""

    #: movable blocks b0.. (default 3, the thesis' Train set)
    n_blocks: int = 3
    #: movable obstacles o0.. (default 2)
    n_obstacles: int = 2
    #: Pandas on the table's back edge (default 2)
    n_robots: int = 2
    #: shortest plan (actions, default 4)
    min_actions: int = 4
    #: longest plan (actions, default 7)
    max_actions: int = 7
    #: probability that a place goes onto a block (default 0.5)
    p_tower: float = 0.5


def _robot_xs(rng: np.random.Generator, n: int) -> list[float]:
    """Base x positions on the back edge, ≥ 0.55 m apart, within ±0.85 m."""
    while True:
        xs = sorted(rng.uniform(-0.85, 0.85, size=n).tolist())
        if all(b - a >= 0.55 for a, b in zip(xs, xs[1:])):
            return xs


def random_problem(seed: int, spec: ProblemSpec = ProblemSpec()) -> Problem:
    """A validated random problem (see the module docstring) named ``conflicts_<seed>``."""
    return problem_from_dict(random_problem_dict(seed, spec), source=f"<random_problem({seed})>")


def random_problem_dict(seed: int, spec: ProblemSpec = ProblemSpec()) -> dict:
    """:func:`random_problem` as a problem-format dictionary (``ftamp-problem/1``)."""
    rng = np.random.default_rng([seed, 17])
    names = "QWERTY"
    robots, bases = [], []
    for i, x in enumerate(_robot_xs(rng, spec.n_robots)):
        y = -_TABLE[1] / 2 + 0.32 + rng.uniform(-0.04, 0.04)
        yaw = 90.0 + rng.uniform(-20.0, 20.0)
        robots.append({"name": names[i], "kind": "panda",
                       "base": {"xyz": [round(x, 4), round(y, 4), _TABLE_TOP],
                                "yaw_deg": round(yaw, 2)}})
        bases.append((x, y))
    items = [(f"b{i}", _BLOCK, 0.09) for i in range(spec.n_blocks)]
    items += [(f"o{i}", _OBSTACLE, 0.1) for i in range(spec.n_obstacles)]
    placed: list[tuple[float, float, float]] = []
    objects = []
    hx, hy = _TABLE[0] / 2 - 0.1, _TABLE[1] / 2 - 0.1
    for name, size, r in items:
        for _ in range(1000):
            x, y = rng.uniform(-hx, hx), rng.uniform(-hy + 0.25, hy)
            if all(math.hypot(x - bx, y - by) >= 0.25 + r for bx, by in bases) and \
               all(math.hypot(x - px, y - py) >= max(0.12, r + pr + 0.02) for px, py, pr in placed):
                break
        else:  # pragma: no cover - the table has room for far more objects than the datasets use
            raise RuntimeError("no free place on the table")
        placed.append((x, y, r))
        shade = rng.uniform(0.2, 0.9)
        color = [0.55, 0.35, 0.15] if name.startswith("o") else [shade, 0.5, 1.0 - shade]
        objects.append({"name": name, "kind": "block", "size": list(size), "init_parent": "table",
                        "init_pose": {"at": [round(x, 4), round(y, 4)],
                                      "yaw_deg": round(float(rng.uniform(0, 180)), 1)},
                        "color": color})
    d = {
        "format": "ftamp-problem/1",
        "name": f"conflicts_{seed}",
        "description": (f"Random conflict-learning scene (seed {seed}): {spec.n_robots} Pandas, "
                        f"{spec.n_blocks} blocks, {spec.n_obstacles} obstacles."),
        "robots": robots,
        "surfaces": [{"name": "table", "size": [_TABLE[0], _TABLE[1], 0.1],
                      "pose": {"xyz": [0.0, 0.0, _TABLE_TOP - 0.05]}, "color": [0.8, 0.8, 0.8]}],
        "objects": objects,
        # the goal only makes a valid problem; the datasets' NLPs come from the random plans
        "goal": {"parents": {"b0": "table"}},
        "actions": {"pick": {}, "place": {}, "handover": {}},
        "settings": {"placement": "centre"},
    }
    return d


def _weight(op_name: str, last: tuple[str, str] | None, p_tower: float) -> float:
    """Sampling weight of an operator name ``kind X R ...`` after ``last`` = (object, source)."""
    parts = op_name.split()
    kind, x = parts[0], parts[1]
    w = 1.0 if x.startswith("b") else 0.4          # obstacles move less often than blocks
    if kind == "place":
        target = parts[3]
        if last is not None and last[0] == x and last[1] in (target, f"{x}_init"):
            return 0.0                             # no straight put-back
        on_block = target.startswith("b") or target.startswith("o")
        w *= p_tower if on_block else (1.0 - p_tower)
    elif kind == "handover":
        w *= 0.5
    return w


def random_plan(domain, seed: int, length: int, p_tower: float = 0.5,
                stream: int = 0) -> list[str] | None:
    """A walk of ``length`` operators of ``domain.task`` from its initial state (see the module
    docstring), or None when 20 walks got stuck. ``stream`` > 0 draws other walks of the same
    seed (the datasets use stream 0)."""
    task = domain.task
    for attempt in range(20):
        rng = np.random.default_rng([seed, 29, attempt] + ([stream] if stream else []))
        state = list(task.init)
        plan: list[str] = []
        last = None
        while len(plan) < length:
            ops = task.applicable_operators(state)
            ws = np.array([_weight(o.name, last, p_tower) for o in ops], dtype=float)
            if not len(ops) or ws.sum() <= 0:
                break
            o = ops[int(rng.choice(len(ops), p=ws / ws.sum()))]
            parts = o.name.split()
            last = (parts[1], parts[3]) if parts[0] == "pick" else None
            plan.append(o.name)
            state = list(task.successor(state, o))
        if len(plan) == length:
            return plan
    return None


@dataclass(frozen=True)
class GeneratedPlan:
    """One generated item before labelling: the problem, its domain and the plan."""

    problem: Problem
    domain: object
    plan: list[str]


def generate(seed: int, spec: ProblemSpec = ProblemSpec()) -> GeneratedPlan | None:
    """The problem of ``seed`` and a random plan of a random length in
    ``[spec.min_actions, spec.max_actions]`` (None when no walk of that length exists)."""
    prob = random_problem(seed, spec)
    domain = domain_from_problem(prob)
    rng = np.random.default_rng([seed, 23])
    length = int(rng.integers(spec.min_actions, spec.max_actions + 1))
    plan = random_plan(domain, seed, length, spec.p_tower)
    if plan is None:
        return None
    return GeneratedPlan(prob, domain, plan)


def planning_problem(seed: int, spec: ProblemSpec = ProblemSpec(), *, walks: int = 40,
                     restarts: int = 3, time_limit: float = 60.0) -> Problem | None:
    """A TAMP problem of the set ``spec`` (thesis ch. 9, "Integration in a Conflict-Based TAMP
    Planner"): the scene of :func:`random_problem` with the goal that a random walk reaches.
    Walks (streams 1, 2, ... of ``seed``, ``spec.max_actions + 2`` operators) are cut at the
    longest prefix of ``spec``'s length that

    * ends with every object placed (none held) and at least one object on another (a tower),
    * has a **feasible** keyframe NLP (one solve, ``restarts`` attempts), so the problem has a
      solution of that length; which plan the planner finds is its own business.

    The goal fixes the parent of every object the prefix moved away from its start. Named
    ``conflicts_plan_<seed>``; None when none of ``walks`` walks qualifies within
    ``time_limit`` seconds of NLP solving."""
    d = random_problem_dict(seed, spec)
    domain = domain_from_problem(problem_from_dict(d, source=f"<random_problem({seed})>"))
    task = domain.task
    objects = [o["name"] for o in d["objects"]]
    ctx = RunContext(SolverConfig(time_limit=time_limit, seed=seed, restarts=restarts),
                     FNPPOptions(), solver="planning_problem")
    oracle = Oracle(ctx)
    for stream in range(1, walks + 1):
        walk = random_plan(domain, seed, spec.max_actions + 2, spec.p_tower, stream=stream)
        if walk is None:
            continue
        state, goal, plan = list(task.init), None, None
        for i, name in enumerate(walk[:spec.max_actions]):
            state = list(task.successor(state, task.operator(name)))
            final = task.state_names(state)
            parents = {x: final[f"parent_{x}"] for x in objects}
            if i + 1 < spec.min_actions or any(p in domain.world.robots
                                               for p in parents.values()):
                continue                                    # too short, or something held
            moved = {x: p for x, p in parents.items() if p != f"{x}_init"}
            if any(p in objects for p in moved.values()):  # a tower
                goal, plan = moved, walk[:i + 1]
        if goal is None:
            continue
        if ctx.deadline.expired:
            return None
        if not oracle.feasible(keyframes_nlp(build_graph(domain, plan))):
            continue
        d = {**d, "name": f"conflicts_plan_{seed}",
             "description": (f"Random conflict-learning TAMP problem (seed {seed}): "
                             f"{spec.n_robots} Pandas, {spec.n_blocks} blocks, "
                             f"{spec.n_obstacles} obstacles; a plan of {len(plan)} actions "
                             "reaches the goal."),
             "goal": {"parents": goal}}
        return problem_from_dict(d, source=f"<planning_problem({seed})>")
    return None
