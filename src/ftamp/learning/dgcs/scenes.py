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

*Assembly* (:func:`assembly_problem_dict`): two mobile Pandas ``Q`` and ``W`` (planar x, y, yaw
bases beside the table's near edge, the arm's ``panda_link0`` at the table top's height; their
bases stay within x ≤ 0.05 for Q, x ≥ -0.05 for W, y in [-0.8, -0.42]) and two blocks, the bar
``A`` on the table's left half and the stem ``B`` on its right half, a goal pad (24-30 cm square)
in the middle, 3-5 obstacles; plan ``pick A Q A_init ; pick B W B_init ; place A Q goal ; place
B W goal``, with the T joint of :class:`ftamp.constraints.relpose.TJoint` between A and B on
the pad at the last keyframe (added by :func:`ftamp.learning.dgcs.generators.assembly_sampling_problem`).

The image τ (:func:`render_tau`) is an orthographic top-down raster of the table in front of the
robot, 64 x 128 pixels of 1.25 cm: columns along world x from -0.8 to 0.8 m, rows along world y
from -0.25 to 0.55 m (row 0 at y = -0.25, nearest the robot base), the camera looking down -z
from 1 m above the table top. Four channels: 0 depth (distance from the camera to the topmost
surface, in metres: 1.0 on the bare table, smaller on objects), 1 the initial objects'
footprint mask (Assembly: both blocks), 2 the goal region's mask, 3 the obstacles' mask.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ftamp.errors import InputError
from ftamp.geometry.shapes import Box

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


def render_tau(obj: Box2 | Sequence[Box2], goal: Box2 | Sequence[Box2],
               obstacles: list[Box2]) -> np.ndarray:
    """τ (4 x 64 x 128, float32) of a scene: depth and the three masks (module docstring);
    ``obj``: the movable block, or several (all in the object mask); ``goal``: the goal
    region, or several (all in the goal mask)."""
    objects = [obj] if isinstance(obj, Box2) else list(obj)
    goals = [goal] if isinstance(goal, Box2) else list(goal)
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
    for ch, boxes in ((1, objects), (2, goals), (3, obstacles)):
        for b in boxes:
            m = mask(b)
            channels[ch][m] = 1.0
            height = np.where(m, np.maximum(height, b.top - TABLE_TOP), height)
    channels[0] = (CAMERA_HEIGHT - height).astype(np.float32)
    return channels


def _box2(pose: np.ndarray, size, table_top: float) -> Box2:
    """The :class:`Box2` of a box of full sizes ``size`` at the world 4×4 ``pose``, its height
    taken from ``table_top`` (τ's heights are above the table top)."""
    pose = np.asarray(pose, dtype=float)
    sx, sy, sz = (float(v) for v in size)
    bottom = float(pose[2, 3]) - sz / 2
    return Box2(float(pose[0, 3]), float(pose[1, 3]), math.atan2(pose[1, 0], pose[0, 0]),
                sx, sy, sz, TABLE_TOP + bottom - table_top)


def tau_of_world(world, goal: dict[str, str]) -> np.ndarray | None:
    """τ of any problem laid out like a table scenario: the objects named in ``goal`` (object →
    goal parent) are the object channel, the surfaces they go to the goal channel, and every
    other obstacle, surface and movable object the obstacles; heights are measured from the
    top of the surface the first goal object starts on (the table). ``world``: a
    :class:`ftamp.pntc.world.World`. ``None`` when the picture cannot be drawn: no goal object,
    a goal parent that is not a surface, or a shape other than a box. For a scenario's own
    problem it is the scene's :meth:`TableScene.tau`."""
    names = [o for o in goal if o in world.objects]
    targets = list(dict.fromkeys(goal[o] for o in names))
    if not names or any(t not in world.surfaces for t in targets):
        return None
    table = world.objects[names[0]].init_support
    if table not in world.surfaces:
        return None
    tp = world.surfaces[table]
    table_top = float(tp.pose[2, 3]) + tp.shape.size[2] / 2

    def box(pose, shape) -> Box2 | None:
        return _box2(pose, shape.size, table_top) if isinstance(shape, Box) else None

    objects = [box(world.objects[o].init_pose, world.objects[o].shape) for o in names]
    goals = [box(world.surfaces[t].pose, world.surfaces[t].shape) for t in targets]
    others = ([box(o.pose, o.shape) for o in world.obstacles.values()]
              + [box(s.pose, s.shape) for n, s in world.surfaces.items()
                 if n != table and n not in targets]
              + [box(o.init_pose, o.shape) for n, o in world.objects.items() if n not in names])
    if any(b is None for b in objects + goals + others):
        return None
    return render_tau(objects, goals, others)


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


#: the most obstacles a scene holds (the rows :meth:`TableScene.to_vector` keeps for them)
MAX_OBSTACLES = 5


@dataclass(frozen=True)
class TableScene:
    """One instance of a table-top scenario: the block, the goal pad and the obstacles; with
    ``obj2``, a second block (Assembly: ``obj`` the bar A, ``obj2`` the stem B)."""

    obj: Box2
    goal: Box2
    obstacles: tuple[Box2, ...]
    obj2: Box2 | None = None

    @property
    def objects(self) -> tuple[Box2, ...]:
        return (self.obj,) if self.obj2 is None else (self.obj, self.obj2)

    def tau(self) -> np.ndarray:
        return render_tau(self.objects, self.goal, list(self.obstacles))

    def to_vector(self) -> np.ndarray:
        """The scene as numbers (block, goal, then up to 5 obstacles, zeros after the last;
        with ``obj2`` an eighth row for it): 7 values per box (x, y, yaw, sx, sy, sz, present),
        49 or 56 numbers."""
        if len(self.obstacles) > MAX_OBSTACLES:
            raise InputError(f"a scene holds at most {MAX_OBSTACLES} obstacles",
                             field="obstacles", value=len(self.obstacles))
        rows = [self.obj, self.goal] + list(self.obstacles)
        out = np.zeros((7 if self.obj2 is None else 8, 7))
        for i, b in enumerate(rows):
            out[i] = (b.x, b.y, b.yaw, b.sx, b.sy, b.sz, 1.0)
        if self.obj2 is not None:
            b = self.obj2
            out[7] = (b.x, b.y, b.yaw, b.sx, b.sy, b.sz, 1.0)
        return out.reshape(-1)


def scene_from_vector(v: np.ndarray) -> TableScene:
    """Inverse of :meth:`TableScene.to_vector` (49 or 56 numbers)."""
    v = np.asarray(v, dtype=float).reshape(-1)
    if v.size not in (49, 56):
        raise InputError("a scene vector has 49 or 56 numbers", field="scene", value=v.size)
    rows = v.reshape(-1, 7)
    boxes = [Box2(*map(float, r[:6])) for r in rows[:7] if r[6] > 0.5]
    obj2 = Box2(*map(float, rows[7][:6])) if len(rows) == 8 else None
    return TableScene(boxes[0], boxes[1], tuple(boxes[2:]), obj2)


def _draw_block(rng: np.random.Generator, at) -> Box2:
    ox, oy = at(rng)
    return Box2(ox, oy, rng.uniform(-math.pi / 2, math.pi / 2), rng.uniform(0.04, 0.07),
                rng.uniform(0.08, 0.15), rng.uniform(0.06, 0.11))


def _sample_scene(rng: np.random.Generator, obj_at, goal_at, obstacle_at,
                  bases: list[tuple[float, float]], n_obstacles: tuple[int, int],
                  tries: int, goal_side: tuple[float, float] = (0.15, 0.25)) -> TableScene | None:
    """Draw the block at ``obj_at(rng)`` (a list of two samplers: two blocks, the second
    ``obj2``) and the goal pad at ``goal_at(rng)`` (apart), then the obstacles one by one at
    ``obstacle_at(rng)`` (rejection sampling on their footprints' circles: apart from the
    blocks, the goal, the robot bases and each other). ``None`` if ``tries`` draws did not
    place them all."""
    samplers = list(obj_at) if isinstance(obj_at, (list, tuple)) else [obj_at]
    for _ in range(tries):
        blocks = [_draw_block(rng, at) for at in samplers]
        obj = blocks[0]
        gx, gy = goal_at(rng)
        side = rng.uniform(*goal_side)
        goal = Box2(gx, gy, rng.uniform(-math.pi / 4, math.pi / 4), side, side, 0.02)
        if not (all(_inside_tau(b) for b in blocks) and _inside_tau(goal)) \
                or not all(_apart(b, [goal] + blocks[:i], 0.12) for i, b in enumerate(blocks)):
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
            if _inside_tau(b) and _apart(b, blocks + [goal], 0.05) \
                    and _apart(b, base_boxes, 0.05) and _apart(b, obstacles, 0.02):
                obstacles.append(b)
        if len(obstacles) == want:
            return TableScene(obj, goal, tuple(obstacles), blocks[1] if len(blocks) > 1 else None)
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


#: Assembly's table (x, y size and centre: the picture τ lies on it) and its mobile Pandas: their
#: initial bases (x, y; facing +y) and base limits ((xmin, xmax), (ymin, ymax)) beside its near edge
ASSEMBLY_TABLE = ((1.7, 0.9), (0.0, 0.15))
ASSEMBLY_BASES = ((-0.4, -0.55), (0.4, -0.55))
ASSEMBLY_BASE_LIMITS = (((-0.85, 0.05), (-0.8, -0.42)), ((-0.05, 0.85), (-0.8, -0.42)))


def _box_at(xs: tuple[float, float], ys: tuple[float, float]):
    def draw(rng: np.random.Generator) -> tuple[float, float]:
        return rng.uniform(*xs), rng.uniform(*ys)
    return draw


def sample_assembly_scene(rng: np.random.Generator, n_obstacles: tuple[int, int] = (3, 5),
                          tries: int = 200) -> TableScene | None:
    """An Assembly scene: the bar A on the table's left part, the stem B on its right part
    (each in reach of its own robot's base range only), a goal pad of 24-30 cm in the middle
    that both reach, obstacles anywhere in the picture."""
    x1 = TAU_X0 + TAU_SHAPE[1] * TAU_RES

    def obstacle_at(r: np.random.Generator) -> tuple[float, float]:
        return r.uniform(TAU_X0 + 0.05, x1 - 0.05), r.uniform(-0.15, 0.5)
    return _sample_scene(rng, [_box_at((-0.75, -0.35), (-0.15, 0.3)),
                               _box_at((0.35, 0.75), (-0.15, 0.3))],
                         _box_at((-0.1, 0.1), (0.0, 0.25)), obstacle_at, [], n_obstacles, tries,
                         goal_side=(0.24, 0.3))


def _pose(b: Box2, z: float) -> dict[str, Any]:
    return {"xyz": [round(b.x, 6), round(b.y, 6), round(z, 6)], "yaw": round(b.yaw, 6)}


def _table_problem(scene: TableScene, name: str, robots: list[dict], actions: dict,
                   plan: list[str], description: str, names: tuple[str, ...] = ("B",),
                   table: tuple = ((2.3, 1.24), (0.0, 0.0))) -> dict[str, Any]:
    """The problem dict of a table scene: ``names`` for its blocks (``scene.objects``), each
    to go onto the goal pad; ``table``: its (x, y) size and centre."""
    g = scene.goal
    (tx, ty), (cx, cy) = table
    colors = ([0.1, 0.7, 0.2], [0.2, 0.3, 0.9])
    return {
        "format": "ftamp-problem/1",
        "name": name,
        "description": description,
        "robots": robots,
        "surfaces": [
            {"name": "table", "size": [tx, ty, 0.1], "pose": {"xyz": [cx, cy, TABLE_TOP - 0.05]},
             "color": [0.8, 0.8, 0.8]},
            {"name": "goal", "size": [round(g.sx, 6), round(g.sy, 6), g.sz],
             "pose": _pose(g, TABLE_TOP + g.sz / 2), "color": [1.0, 0.0, 0.0]},
        ],
        "obstacles": [{"name": f"obs{i}", "size": [round(b.sx, 6), round(b.sy, 6), round(b.sz, 6)],
                       "pose": _pose(b, TABLE_TOP + b.sz / 2), "color": [0.4, 0.26, 0.13]}
                      for i, b in enumerate(scene.obstacles)],
        "objects": [{"name": n, "kind": "block",
                     "size": [round(o.sx, 6), round(o.sy, 6), round(o.sz, 6)],
                     "init_parent": "table",
                     "init_pose": {"at": [round(o.x - cx, 6), round(o.y - cy, 6)],
                                   "yaw": round(o.yaw, 6)},
                     "color": colors[i % 2]} for i, (n, o) in enumerate(zip(names, scene.objects))],
        "goal": {"parents": {n: "goal" for n in names}},
        "actions": actions,
        "plan": plan,
        "settings": {"placement": "centre", "grasps": {n: ["two_finger"] for n in names}},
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


def _mobile_panda(name: str, base: tuple[float, float], limits) -> dict[str, Any]:
    return {"name": name, "kind": "mobile_panda",
            "base": {"xyz": [base[0], base[1], TABLE_TOP], "yaw_deg": 90},
            "base_limits": [list(limits[0]), list(limits[1])]}


def assembly_problem_dict(scene: TableScene) -> dict[str, Any]:
    """The problem (file schema) of an Assembly scene: Q picks A, W picks B, Q places A and W
    places B on the goal pad (the T joint between them is not part of the file schema; the
    scenario's NLP adds it). The robots may ``move``, so each base is *parked* along the plan
    (no start_move in it): PNTC ties it across consecutive keyframes (BaseFixed)."""
    if scene.obj2 is None:
        raise InputError("an Assembly scene has two blocks", field="obj2", value=None,
                         has_value=True)
    robots = [_mobile_panda(n, b, lim) for n, b, lim in zip("QW", ASSEMBLY_BASES,
                                                            ASSEMBLY_BASE_LIMITS)]
    return _table_problem(
        scene, "dgcs_assembly", robots,
        {"pick": {"pairs": {"Q": ["A"], "W": ["B"]}}, "place": {"targets": ["goal"]},
         "move": {"robots": ["Q", "W"]}},
        ["pick A Q A_init", "pick B W B_init", "place A Q goal", "place B W goal"],
        "DGCS Assembly: two mobile Pandas pick a block each and join them into a T on the pad.",
        names=("A", "B"), table=ASSEMBLY_TABLE)
