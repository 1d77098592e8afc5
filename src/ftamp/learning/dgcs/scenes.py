"""DGCS scenarios as problem generators, and the problem-instance image τ (thesis ch. 8).

A scenario turns a seed into a problem (an :class:`ftamp.scene.Problem` built with
:func:`ftamp.scene.problem_from_dict`) and a fixed task plan, whose keyframe NLP (PNTC's graph
of the plan without trajectories, compacted: :class:`ftamp.sampling.problem.SamplingProblem`)
is the factored NLP the generative models sample for.

*Pick and Place* (:func:`pick_place_problem`): one Panda ``Q`` (base at (0, -0.3) on the table
top, z = 0.6, facing +y, as in ``sample_pick_place.yaml``) moves the block ``B`` (random size,
position and yaw in the arm's reach) into the goal region ``goal`` (a random pad, 15-25 cm
square), with 3-5 box obstacles of random size, yaw and position on the table in between.
Plan ``pick B Q B_init ; place B Q goal``; keyframe variables (compacted) ``B_1`` (grasp: B
relative to Q's gripper, 6), ``Q_1`` (pick configuration, 7), ``B_2`` (B relative to the goal
pad, 6), ``Q_2`` (place configuration, 7).

*Handover* (:func:`handover_problem_dict`): two fixed-base Pandas ``Q`` and ``W`` (bases at
(-0.4, -0.3) and (0.4, -0.3), as in ``sample_handover_*.yaml``; the thesis' robots are mobile);
the block lies on Q's outer side, the goal pad on W's, 3-5 obstacles anywhere on the table in
the picture; plan ``pick B Q B_init ;
handover B Q W ; place B W goal``; nine keyframe variables (``B_k``, ``Q_k``, ``W_k``, k = 1..3).

The image τ (:func:`render_tau`) is an orthographic top-down raster of the table in front of the
robot, 64 x 128 pixels of 1.25 cm: columns along world x from -0.8 to 0.8 m, rows along world y
from -0.25 to 0.55 m (row 0 at y = -0.25, nearest the robot base), the camera looking down -z
from 1 m above the table top. Four channels: 0 depth (distance from the camera to the topmost
surface, in metres: 1.0 on the bare table, smaller on objects), 1 the initial object's
footprint mask, 2 the goal region's mask, 3 the obstacles' mask.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: the table top height [m] of every scenario
TABLE_TOP = 0.6
#: raster of τ: (rows, columns), metres per pixel, world x of column 0's left edge, world y of
#: row 0's lower edge, camera height above the table top
TAU_SHAPE = (64, 128)
TAU_RES = 0.0125
TAU_X0 = -0.8
TAU_Y0 = -0.25
CAMERA_HEIGHT = 1.0
#: channel names of τ, in order
TAU_CHANNELS = ("depth", "object", "goal", "obstacles")

_BASE = (0.0, -0.3)           # Q's base, as in sample_pick_place.yaml
_REACH = (0.35, 0.65)         # [m] horizontal distance from the base: comfortably reachable


@dataclass(frozen=True)
class Box2:
    """A box standing upright on the table: centre (x, y), yaw, full sizes (sx, sy, sz)."""

    x: float
    y: float
    yaw: float
    sx: float
    sy: float
    sz: float
    z0: float = TABLE_TOP    #: height of its bottom face

    @property
    def radius(self) -> float:
        """Radius of the footprint's circumscribed circle."""
        return 0.5 * math.hypot(self.sx, self.sy)

    @property
    def top(self) -> float:
        return self.z0 + self.sz


def render_tau(obj: Box2, goal: Box2, obstacles: list[Box2]) -> np.ndarray:
    """τ (4 x 64 x 128, float32) of a scene: depth and the three masks (module docstring)."""
    rows, cols = TAU_SHAPE
    xs = TAU_X0 + (np.arange(cols) + 0.5) * TAU_RES
    ys = TAU_Y0 + (np.arange(rows) + 0.5) * TAU_RES
    X, Y = np.meshgrid(xs, ys)                        # (rows, cols): Y along rows

    def mask(b: Box2) -> np.ndarray:
        c, s = math.cos(b.yaw), math.sin(b.yaw)
        dx, dy = X - b.x, Y - b.y
        u, v = c * dx + s * dy, -s * dx + c * dy      # pixel centre in the box frame
        return (np.abs(u) <= b.sx / 2) & (np.abs(v) <= b.sy / 2)

    height = np.zeros(TAU_SHAPE)
    channels = np.zeros((4,) + TAU_SHAPE, dtype=np.float32)
    for ch, boxes in ((1, [obj]), (2, [goal]), (3, obstacles)):
        for b in boxes:
            m = mask(b)
            channels[ch][m] = 1.0
            height = np.where(m, np.maximum(height, b.top - TABLE_TOP), height)
    channels[0] = (CAMERA_HEIGHT - height).astype(np.float32)
    return channels


def _in_reach(rng: np.random.Generator, lo: float = _REACH[0], hi: float = _REACH[1],
              angle=(math.radians(15), math.radians(165))) -> tuple[float, float]:
    """A point at a distance in [lo, hi] from the base, in front of it (+y half-plane)."""
    r = rng.uniform(lo, hi)
    a = rng.uniform(*angle)
    return _BASE[0] + r * math.cos(a), _BASE[1] + r * math.sin(a)


def _inside_tau(b: Box2) -> bool:
    x1 = TAU_X0 + TAU_SHAPE[1] * TAU_RES
    y1 = TAU_Y0 + TAU_SHAPE[0] * TAU_RES
    return (TAU_X0 + b.radius <= b.x <= x1 - b.radius) and (TAU_Y0 + b.radius <= b.y <= y1 - b.radius)


def _apart(b: Box2, others: list[Box2], gap: float) -> bool:
    return all(math.hypot(b.x - o.x, b.y - o.y) >= b.radius + o.radius + gap for o in others)


@dataclass(frozen=True)
class TableScene:
    """One instance of a table-top scenario: the block, the goal pad and the obstacles."""

    obj: Box2
    goal: Box2
    obstacles: tuple[Box2, ...]

    def tau(self) -> np.ndarray:
        return render_tau(self.obj, self.goal, list(self.obstacles))

    def to_vector(self) -> np.ndarray:
        """The scene as numbers (block, goal, then up to 5 obstacles, zeros after the last):
        7 values per box (x, y, yaw, sx, sy, sz, present)."""
        rows = [self.obj, self.goal] + list(self.obstacles)
        out = np.zeros((7, 7))
        for i, b in enumerate(rows):
            out[i] = (b.x, b.y, b.yaw, b.sx, b.sy, b.sz, 1.0)
        return out.reshape(-1)


def _sample_scene(rng: np.random.Generator, obj_at, goal_at, obstacle_at,
                  bases: list[tuple[float, float]], n_obstacles: tuple[int, int],
                  tries: int) -> TableScene | None:
    """Draw the block at ``obj_at(rng)`` and the goal pad at ``goal_at(rng)`` (apart), then the
    obstacles one by one at ``obstacle_at(rng)`` (rejection sampling on their footprints'
    circles: apart from the block, the goal, the robot bases and each other). ``None`` if
    ``tries`` draws did not place them all."""
    for _ in range(tries):
        ox, oy = obj_at(rng)
        obj = Box2(ox, oy, rng.uniform(-math.pi / 2, math.pi / 2), rng.uniform(0.04, 0.07),
                   rng.uniform(0.08, 0.15), rng.uniform(0.06, 0.11))
        gx, gy = goal_at(rng)
        side = rng.uniform(0.15, 0.25)
        goal = Box2(gx, gy, rng.uniform(-math.pi / 4, math.pi / 4), side, side, 0.02)
        if not (_inside_tau(obj) and _inside_tau(goal)) or not _apart(obj, [goal], 0.12):
            continue
        base_boxes = [Box2(bx, by, 0.0, 0.2, 0.2, 0.0) for bx, by in bases]
        want = int(rng.integers(n_obstacles[0], n_obstacles[1] + 1))
        obstacles: list[Box2] = []
        for _ in range(tries):
            if len(obstacles) == want:
                break
            x, y = obstacle_at(rng)
            b = Box2(x, y, rng.uniform(-math.pi, math.pi), rng.uniform(0.04, 0.1),
                     rng.uniform(0.04, 0.1), rng.uniform(0.1, 0.3))
            if _inside_tau(b) and _apart(b, [obj, goal], 0.05) and _apart(b, base_boxes, 0.05) \
                    and _apart(b, obstacles, 0.02):
                obstacles.append(b)
        if len(obstacles) == want:
            return TableScene(obj, goal, tuple(obstacles))
    return None


def sample_pick_place_scene(rng: np.random.Generator, n_obstacles: tuple[int, int] = (3, 5),
                            tries: int = 200) -> TableScene | None:
    """A Pick and Place scene: the block and the goal both in Q's reach, the obstacles 0.25-0.8 m
    from Q's base (module docstring)."""
    return _sample_scene(rng, _in_reach, _in_reach,
                         lambda r: _in_reach(r, 0.25, 0.8, (math.radians(5), math.radians(175))),
                         [_BASE], n_obstacles, tries)


#: the two Pandas of Handover, as in ``sample_handover_*.yaml``
HANDOVER_BASES = ((-0.4, -0.3), (0.4, -0.3))


def _near(base: tuple[float, float], angle: tuple[float, float]):
    def draw(rng: np.random.Generator) -> tuple[float, float]:
        r = rng.uniform(*_REACH)
        a = rng.uniform(*angle)
        return base[0] + r * math.cos(a), base[1] + r * math.sin(a)
    return draw


def sample_handover_scene(rng: np.random.Generator, n_obstacles: tuple[int, int] = (3, 5),
                          tries: int = 200) -> TableScene | None:
    """A Handover scene: the block on Q's outer side (out of W's reach), the goal pad on W's
    outer side (out of Q's reach), obstacles anywhere in the picture in the robots' reach."""
    far = (math.radians(100), math.radians(160))      # left of Q's base
    x1 = TAU_X0 + TAU_SHAPE[1] * TAU_RES

    def obstacle_at(r: np.random.Generator) -> tuple[float, float]:
        return r.uniform(TAU_X0 + 0.05, x1 - 0.05), r.uniform(-0.05, 0.5)
    return _sample_scene(rng, _near(HANDOVER_BASES[0], far),
                         _near(HANDOVER_BASES[1], (math.pi - far[1], math.pi - far[0])),
                         obstacle_at, list(HANDOVER_BASES), n_obstacles, tries)


def _pose(b: Box2, z: float) -> dict[str, Any]:
    return {"xyz": [round(b.x, 6), round(b.y, 6), round(z, 6)], "yaw": round(b.yaw, 6)}


def _table_problem(scene: TableScene, name: str, robots: list[dict], actions: dict,
                   plan: list[str], description: str) -> dict[str, Any]:
    o, g = scene.obj, scene.goal
    return {
        "format": "ftamp-problem/1",
        "name": name,
        "description": description,
        "robots": robots,
        "surfaces": [
            {"name": "table", "size": [2.3, 1.24, 0.1], "pose": {"xyz": [0.0, 0.0, TABLE_TOP - 0.05]},
             "color": [0.8, 0.8, 0.8]},
            {"name": "goal", "size": [round(g.sx, 6), round(g.sy, 6), g.sz],
             "pose": _pose(g, TABLE_TOP + g.sz / 2), "color": [1.0, 0.0, 0.0]},
        ],
        "obstacles": [{"name": f"obs{i}", "size": [round(b.sx, 6), round(b.sy, 6), round(b.sz, 6)],
                       "pose": _pose(b, TABLE_TOP + b.sz / 2), "color": [0.4, 0.26, 0.13]}
                      for i, b in enumerate(scene.obstacles)],
        "objects": [{"name": "B", "kind": "block",
                     "size": [round(o.sx, 6), round(o.sy, 6), round(o.sz, 6)],
                     "init_parent": "table",
                     "init_pose": {"at": [round(o.x, 6), round(o.y, 6)], "yaw": round(o.yaw, 6)},
                     "color": [0.1, 0.7, 0.2]}],
        "goal": {"parents": {"B": "goal"}},
        "actions": actions,
        "plan": plan,
        "settings": {"placement": "centre", "grasps": {"B": ["two_finger"]}},
    }


def _panda(name: str, base: tuple[float, float]) -> dict[str, Any]:
    return {"name": name, "kind": "panda", "base": {"xyz": [base[0], base[1], TABLE_TOP],
                                                     "yaw_deg": 90}}


def pick_place_problem_dict(scene: TableScene) -> dict[str, Any]:
    """The problem (file schema) of a Pick and Place scene."""
    return _table_problem(scene, "dgcs_pick_place", [_panda("Q", _BASE)],
                          {"pick": {"robots": ["Q"]}, "place": {"targets": ["goal"]}},
                          ["pick B Q B_init", "place B Q goal"],
                          "DGCS Pick and Place: Q moves B into the goal region among obstacles.")


def handover_problem_dict(scene: TableScene) -> dict[str, Any]:
    """The problem (file schema) of a Handover scene: Q picks B, hands it to W, W places it."""
    return _table_problem(
        scene, "dgcs_handover", [_panda("Q", HANDOVER_BASES[0]), _panda("W", HANDOVER_BASES[1])],
        {"pick": {"robots": ["Q"]}, "handover": {}, "place": {"robots": ["W"], "targets": ["goal"]}},
        ["pick B Q B_init", "handover B Q W", "place B W goal"],
        "DGCS Handover: Q picks B, hands it over to W, W places it into the goal region.")
