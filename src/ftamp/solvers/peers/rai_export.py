"""Our problem model as rai's LGP input: a ``.g`` scene, a ``.lgp`` description and a FOL file.

The export is plain text; it imports nothing of rai (``robotic``), so it can be written and
inspected where rai is not installed. What it writes:

* **robots** from the same pinocchio model the solvers use (the URDF of the problem, fingers
  locked, base pose baked in): one frame per joint origin (``<R>_<joint>_origin``, the joint
  placement at full precision) and one per joint (``<R>_<joint>``, ``hingeZ`` / ``transX`` /
  ``transY`` …, with the model's limits and ``q_init``), one frame per collision body — the
  capsules and rounded boxes fitted to the URDF collision meshes that our optimiser uses
  (``<R>_<link>``), or with ``geometry="meshes"`` the URDF collision meshes themselves
  (``<R>_geom<i>``) — and the
  frames rai's LGP actions look for: ``<R>_gripper`` (``logical: {is_gripper}``) at our gripper
  frame turned into rai's gripper convention (its z axis pointing back out of the fingers, its x
  axis the finger axis), and ``<R>_palm`` (the hand's collision geometry);
* **surfaces and obstacles** as ``ssBox`` frames (placeable surfaces with
  ``logical: {is_box, is_place}``);
* **objects** as ``ssBox`` / ``sphere`` / ``capsule`` frames with ``joint: rigid``, parented to
  the frame they rest on (rai derives ``(on support X)`` from the kinematic parent), with
  ``logical: {is_object, is_box, is_place}`` (a block is a place for stacking);
* the **collision pairs** in the ``.lgp`` file's ``coll:`` list: every robot geometry against
  every object, surface and obstacle and every geometry of every other robot, and every
  object against every other object, surface and obstacle. The only pairs left out are the
  ones our validator allows as well: a robot's mount links against the surface it stands on.
  rai's own broad-phase collisions are off (``genericCollisions: false``): the list is the
  whole collision model, not a guess from contact flags;
* the **logic**: a FOL file with the three actions rai's default TAMP abstraction implements
  for pick-and-place — ``pick_touch Obj From Hand``, ``place_straightOn Obj Hand To`` and
  ``handover Obj From To`` — restricted by facts (``canPick``, ``canPlace``, ``canHand``) to
  exactly the grounded operators of our task, and a terminal condition from our goal.

An action rai cannot express (``push``, ``move``, picking a stack) or a goal it cannot
(an object back at its initial placement) raises :class:`Unsupported` naming it — never a
partial export.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ftamp.errors import InputError
from ftamp.geometry.shapes import Box, Capsule, Sphere

__all__ = ["RaiExport", "Unsupported", "export_domain", "rai_plan_to_ours", "SUPPORTED_OPERATORS",
           "robot_frame", "gripper_offset"]

#: our PNTC operators and the rai action each becomes
SUPPORTED_OPERATORS = {"pick": "pick_touch", "place": "place_straightOn", "handover": "handover"}
#: rai's pick actions: ``touch`` (the gripper point on the object's surface, any shape) or
#: ``box`` (rai's box grasp: the fingers across the box's y axis, centred on it, the palm clear)
PICKS = {"touch": "pick_touch", "box": "pick_box"}
#: operators rai's default abstraction has no action for, by the problem-file action they come from
_UNSUPPORTED = {"push_start": "push", "push_end": "push", "start_move": "move",
                "end_move": "move", "pick_stack": "pick (stacks: true)",
                "place_stack": "place (stacks: true)"}

#: rai joint type of each pinocchio joint model
_JOINTS = {"JointModelRX": "hingeX", "JointModelRY": "hingeY", "JointModelRZ": "hingeZ",
           "JointModelPX": "transX", "JointModelPY": "transY", "JointModelPZ": "transZ"}


class Unsupported(InputError):
    """The problem has an action (or goal) rai's LGP solver cannot express; ``action`` names it."""

    def __init__(self, action: str, reason: str):
        self.action = action
        super().__init__(f"unsupported: rai's LGP solver cannot express it: {reason}",
                         field="actions",
                         value=action)


@dataclass(frozen=True)
class RaiExport:
    """The three files of an exported problem, and the names that map rai's answer back."""

    scene: str                       #: the .g scene
    lgp: str                         #: the .lgp description (names ``fol_file``)
    fol: str                         #: the FOL file
    fol_file: str = "problem.fol"
    #: robot -> (rai frame of each joint, in our q order)
    joints: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: rai gripper frame -> robot
    grippers: dict[str, str] = field(default_factory=dict)
    objects: tuple[str, ...] = ()
    pairs: tuple[tuple[str, str], ...] = ()

    def write(self, folder: str | Path) -> Path:
        """Write ``scene.g``, ``problem.lgp`` and the FOL file into ``folder``; returns the
        path of the ``.lgp``."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "scene.g").write_text(self.scene)
        (folder / self.fol_file).write_text(self.fol)
        p = folder / "problem.lgp"
        p.write_text(self.lgp)
        return p


# -- numbers and poses --------------------------------------------------------------------------

def _f(x: float) -> str:
    return repr(float(x)) if x != 0 else "0"


def _Q(T: np.ndarray) -> str:
    """rai's ``Q: [x, y, z, qw, qx, qy, qz]`` of a 4×4 (full precision)."""
    import pinocchio as pin
    q = pin.Quaternion(np.asarray(T[:3, :3], dtype=float))
    q.normalize()
    v = [T[0, 3], T[1, 3], T[2, 3], q.w, q.x, q.y, q.z]
    return "[" + ", ".join(_f(c) for c in v) + "]"


def _T(se3) -> np.ndarray:
    return np.asarray(se3.homogeneous, dtype=float)


#: rai's gripper frame in our gripper frame (z = approach out of the fingers, y = finger axis):
#: rai's z points back out of the fingers and its x is the finger axis — Rz(-90°)·Ry(180°)
def gripper_offset() -> np.ndarray:
    Rz = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])   # Rz(-90°)
    Ry = np.diag([-1.0, 1.0, -1.0])                                       # Ry(180°)
    T = np.eye(4)
    T[:3, :3] = Rz @ Ry
    return T


def robot_frame(robot: str, frame: str) -> str:
    """The rai frame name of robot ``robot``'s frame (joint or link) ``frame``."""
    return f"{robot}_{frame}"


# -- the scene ----------------------------------------------------------------------------------

def _geometry(g, field_name: str) -> str:
    import coal
    if isinstance(g, coal.BVHModelBase):
        raise AssertionError("meshes are written from their file")  # pragma: no cover
    if isinstance(g, coal.Box):
        s = 2 * np.asarray(g.halfSide, dtype=float)
        return f"shape: ssBox, size: [{_f(s[0])}, {_f(s[1])}, {_f(s[2])}, 0]"
    if isinstance(g, coal.Sphere):
        return f"shape: sphere, size: [{_f(g.radius)}]"
    if isinstance(g, coal.Capsule):
        return f"shape: capsule, size: [{_f(2 * g.halfLength)}, {_f(g.radius)}]"
    if isinstance(g, coal.Cylinder):
        return f"shape: cylinder, size: [{_f(2 * g.halfLength)}, {_f(g.radius)}]"
    raise InputError("a collision geometry rai's scene format has no shape for",
                     field=field_name, value=type(g).__name__)


def _shape(shape, field_name: str) -> tuple[str, float]:
    """(rai shape attributes, the shape's height along its z) of one of our shapes."""
    if isinstance(shape, Box):
        s = np.asarray(shape.size, dtype=float)
        r = float(getattr(shape, "rounding", 0.0) or 0.0)
        return f"shape: ssBox, size: [{_f(s[0])}, {_f(s[1])}, {_f(s[2])}, {_f(r)}]", float(s[2])
    if isinstance(shape, Sphere):
        return f"shape: sphere, size: [{_f(shape.radius)}]", 2 * float(shape.radius)
    if isinstance(shape, Capsule):
        return (f"shape: capsule, size: [{_f(shape.length)}, {_f(shape.radius)}]",
                float(shape.length + 2 * shape.radius))
    raise InputError("an object shape rai's scene format has no shape for", field=field_name,
                     value=type(shape).__name__)


def _robot_lines(name, entity, mount: str | None, geometry: str) -> tuple[list[str], list[str], tuple[str, ...],
                                                           list[str], list[str]]:
    """(.g lines, geometry frames, joint frames, mount geometry frames, hand geometry frames)."""
    robot = entity.model
    m = robot.model
    q0 = np.asarray(entity.q_init, dtype=float)
    lines = [f"{name}_base(world): {{ }}"]
    joint_frame = {0: f"{name}_base"}
    joints = []
    for j in range(1, m.njoints):
        jm = m.joints[j]
        kind = _JOINTS.get(jm.shortname())
        if kind is None:
            raise InputError("a joint type rai's scene format has no joint for",
                             field=f"robots.{name}.joints", value=f"{m.names[j]} ({jm.shortname()})")
        jn = robot_frame(name, m.names[j])
        parent = joint_frame[m.parents[j]]
        lo, hi = robot.lower[jm.idx_q], robot.upper[jm.idx_q]
        lines.append(f"{jn}_origin({parent}): {{ Q: {_Q(_T(m.jointPlacements[j]))} }}")
        lines.append(f"{jn}({jn}_origin): {{ joint: {kind}, limits: [{_f(lo)}, {_f(hi)}], "
                     f"q: {_f(q0[jm.idx_q])} }}")
        joint_frame[j] = jn
        joints.append(jn)
    geoms, mount_geoms, hand_geoms = [], [], []
    hand_links = set(getattr(entity, "hand_bodies", ())) | {"panda_hand"}
    mount_links = set(getattr(entity, "mount_bodies", ()))

    def add(gname, parent, link, pose_T, shape):
        lines.append(f"{gname}({parent}): {{ Q: {_Q(pose_T)}, {shape}, color: [.9, .9, .9, .5] }}")
        geoms.append(gname)
        if link in mount_links and mount is not None:
            mount_geoms.append(gname)
        if link in hand_links:
            hand_geoms.append(gname)

    if geometry == "bodies" and robot.collision_bodies:
        for b in robot.collision_bodies:
            fr = m.frames[robot.frame_id(b.frame)]
            shape, _ = _shape(b.shape, f"robots.{name}.collision_bodies.{b.name}")
            add(f"{name}_{b.name}", joint_frame[fr.parentJoint], b.link or b.frame,
                _T(fr.placement) @ np.asarray(b.local_pose, dtype=float), shape)
    else:
        for i, go in enumerate(robot.collision_model.geometryObjects):
            path = _mesh_path(go)
            if path:
                if not Path(path).is_file():
                    raise InputError("collision mesh file not found",
                                     field=f"robots.{name}.geometry", value=path)
                sc = np.asarray(go.meshScale, dtype=float)
                scale = "" if np.allclose(sc, 1.0) else (
                    f", meshscale: [{_f(sc[0])}, {_f(sc[1])}, {_f(sc[2])}]")
                shape = f"shape: mesh, mesh: <{path}>{scale}"
            else:
                shape = _geometry(go.geometry, f"robots.{name}.geometry[{i}]")
            add(f"{name}_geom{i}", joint_frame[go.parentJoint], m.frames[go.parentFrame].name,
                _T(go.placement), shape)
    gf = robot.gripper_frame
    fid = robot.frame_id(gf)
    fr = m.frames[fid]
    T = _T(fr.placement) @ gripper_offset()
    lines.append(f"{name}_gripper({joint_frame[fr.parentJoint]}): {{ Q: {_Q(T)}, shape: marker, "
                 f"size: [.03], logical: {{ is_gripper }} }}")
    # the palm rai's box grasps keep clear of: the hand's collision geometry
    hand = [i for i, go in enumerate(robot.collision_model.geometryObjects)
            if m.frames[go.parentFrame].name == "panda_hand"]
    if hand:
        go = robot.collision_model.geometryObjects[hand[0]]
        path = _mesh_path(go)
        shape = (f"shape: mesh, mesh: <{path}>" if path
                 else _geometry(go.geometry, f"robots.{name}.palm"))
        lines.append(f"{name}_palm({joint_frame[go.parentJoint]}): {{ Q: {_Q(_T(go.placement))}, "
                     f"{shape}, color: [1, 1, 1, .1] }}")
    return lines, geoms, tuple(joints), mount_geoms, hand_geoms


def _mesh_path(go) -> str:
    """The mesh file of a URDF collision geometry ('' for a primitive: pinocchio names those
    'BOX', 'SPHERE', ...)."""
    import coal
    path = getattr(go, "meshPath", "") or ""
    return path if isinstance(go.geometry, coal.BVHModelBase) else ""


def _mount_surface(world, entity) -> str | None:
    """The surface a robot stands on: the one whose top face is within 2 cm under its base."""
    base = np.asarray(entity.model.base_pose.translation, dtype=float)
    for s in world.surfaces.values():
        top = s.pose[2, 3] + 0.5 * float(np.asarray(s.shape.size)[2])
        local = np.linalg.solve(s.pose, np.append(base, 1.0))[:2]
        half = 0.5 * np.asarray(s.shape.size, dtype=float)[:2]
        if -0.02 <= base[2] - top <= 0.02 and np.all(np.abs(local) <= half + 1e-9):
            return s.name
    return None


def _check_supported(domain) -> None:
    for op in domain.task.operators:
        kind = op.name.split()[0]
        if kind in _UNSUPPORTED:
            raise Unsupported(_UNSUPPORTED[kind],
                              f"its default TAMP abstraction has no action for '{kind}' "
                              f"(operator '{op.name}'); it implements pick, place and handover")
        if kind not in SUPPORTED_OPERATORS:
            raise Unsupported(kind, f"operator '{op.name}' has no rai action")
    for obj, value in domain.goal.items():
        if obj.startswith("robot_"):
            continue
        if str(value).endswith("_init"):
            raise Unsupported(f"goal {obj} = {value}",
                              "a goal 'back at its initial placement' is a pose, not a logic "
                              "fact of rai's FOL (its 'on' keeps no pose)")


GEOMETRIES = ("bodies", "meshes")


def export_domain(domain, geometry: str = "bodies", pick: str = "touch") -> RaiExport:
    """The rai export of a built :class:`~ftamp.pntc.Domain` (see the module docstring);
    raises :class:`Unsupported` for an action or goal rai cannot express.

    ``geometry``: ``bodies`` (default) — each robot's collision bodies, the capsules and
    rounded boxes our optimiser uses, fitted to and containing the URDF collision meshes (a
    motion clear of them is clear of the meshes); ``meshes`` — the URDF collision meshes
    themselves (what our validator checks; rai's distances on them cost far more).
    ``pick``: rai's pick action, ``touch`` (default) or ``box`` (:data:`PICKS`)."""
    if pick not in PICKS:
        raise InputError(f"unknown rai pick; one of {list(PICKS)}", field="pick", value=pick)
    if geometry not in GEOMETRIES:
        raise InputError(f"unknown robot geometry; one of {list(GEOMETRIES)}", field="geometry",
                         value=geometry)
    _check_supported(domain)
    w = domain.world
    lines = ["world: {}"]
    joints: dict[str, tuple[str, ...]] = {}
    grippers: dict[str, str] = {}
    robot_geoms: dict[str, list[str]] = {}
    mounts: dict[str, tuple[str | None, list[str]]] = {}
    for name, ent in w.robots.items():
        mount = _mount_surface(w, ent)
        rl, geoms, js, mount_geoms, _ = _robot_lines(name, ent, mount, geometry)
        lines += rl
        joints[name] = js
        grippers[f"{name}_gripper"] = name
        robot_geoms[name] = geoms
        mounts[name] = (mount, mount_geoms)
    statics = []
    for s in w.surfaces.values():
        shape, _ = _shape(s.shape, f"surfaces.{s.name}.size")
        logical = ", logical: { is_box, is_place }" if s.placeable else ""
        c = ", ".join(_f(x) for x in s.rgba[:3])
        lines.append(f"{s.name}(world): {{ Q: {_Q(s.pose)}, {shape}, color: [{c}]{logical} }}")
        statics.append(s.name)
    for o in w.obstacles.values():
        shape, _ = _shape(o.shape, f"obstacles.{o.name}.shape")
        c = ", ".join(_f(x) for x in o.rgba[:3])
        lines.append(f"{o.name}(world): {{ Q: {_Q(o.pose)}, {shape}, color: [{c}] }}")
        statics.append(o.name)
    # objects, parents before children (rai needs a frame's parent defined first)
    placed: set[str] = set()
    todo = list(w.objects.values())
    while todo:
        ready = [o for o in todo if o.init_support is None or o.init_support not in w.objects
                 or o.init_support in placed]
        if not ready:
            raise InputError("objects rest on each other in a cycle", field="objects",
                             value=sorted(o.name for o in todo))
        for o in ready:
            parent = o.init_support if o.init_support in (*w.surfaces, *w.objects) else "world"
            P = np.eye(4) if parent == "world" else (
                w.surfaces[parent].pose if parent in w.surfaces else w.objects[parent].init_pose)
            rel = np.linalg.solve(P, o.init_pose)
            if o.shape_offset is not None and not np.allclose(o.shape_offset, np.eye(4)):
                rel = rel @ np.asarray(o.shape_offset, dtype=float)
            shape, _ = _shape(o.shape, f"objects.{o.name}.size")
            logical = "is_object, is_place" + (", is_box" if isinstance(o.shape, Box) else "")
            c = ", ".join(_f(x) for x in o.rgba[:3])
            lines.append(f"{o.name}({parent}): {{ Q: {_Q(rel)}, joint: rigid, {shape}, "
                         f"color: [{c}], logical: {{ {logical} }} }}")
            placed.add(o.name)
        todo = [o for o in todo if o.name not in placed]
    objects = tuple(w.objects)
    # collision pairs
    pairs: list[tuple[str, str]] = []
    rnames = list(w.robots)
    for i, r in enumerate(rnames):
        mount, mount_geoms = mounts[r]
        for g in robot_geoms[r]:
            for x in (*objects, *statics):
                if x == mount and g in mount_geoms:
                    continue
                pairs.append((g, x))
            for r2 in rnames[i + 1:]:
                for g2 in robot_geoms[r2]:
                    pairs.append((g, g2))
    for i, a in enumerate(objects):
        for b in (*objects[i + 1:], *statics):
            pairs.append((a, b))
    names = [ln.split("(", 1)[0] for ln in lines[1:]]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError("two exported rai frames get the same name (a robot's frames are "
                         "named <robot>_<frame>; rename the entity)", field="names", value=dup)
    scene = "\n".join(lines) + "\n"
    return RaiExport(scene=scene, lgp=_lgp(domain, pairs), fol=_fol(domain, grippers, PICKS[pick]),
                     joints=joints, grippers=grippers, objects=objects, pairs=tuple(pairs))


# -- the logic ----------------------------------------------------------------------------------

def _goal_literals(domain) -> list[str]:
    """Our goal as FOL literals; a robot's ``free`` is the negated ``busy`` of its gripper."""
    lits = []
    for key, value in sorted(domain.goal.items()):
        if key.startswith("robot_"):
            r = key[len("robot_"):]
            lits.append(f"(busy {r}_gripper)" + ("" if value == "full" else "!"))
        elif value in domain.world.robots:
            lits.append(f"(on {value}_gripper {key})")
        else:
            lits.append(f"(on {value} {key})")
    return lits


def _lgp(domain, pairs) -> str:
    coll = "\n".join(f"{a} {b}" for a, b in pairs)
    return (f"fol: <problem.fol>\n"
            f"terminal: \"(goalReached)\"\n"
            f"genericCollisions: false\n"
            f"coll: [{coll}]\n")


def _fol(domain, grippers, pick: str = "pick_touch") -> str:
    """The FOL file: rai's pick-by-touch domain with the grounded operators of our task as
    facts (one literal per line: rai 0.4.2's parser wants it so)."""
    facts = set()
    for op in domain.task.operators:
        parts = op.name.split()
        kind = parts[0]
        if kind == "pick":
            x, r = parts[1], parts[2]
            facts.add(f"(canPick {r}_gripper {x})")
        elif kind == "place":
            x, r, s = parts[1], parts[2], parts[3]
            facts.add(f"(canPlace {r}_gripper {x} {s})")
        elif kind == "handover":
            x, r1, r2 = parts[1], parts[2], parts[3]
            facts.add(f"(canHand {r1}_gripper {r2}_gripper {x})")
    symbols = ["is_gripper", "is_object", "is_place", "is_pose", "is_box", "is_sphere",
               "is_capsule", "on", "busy", "movable", "canPick", "canPlace", "canHand",
               "covered", "held", "is_surface", "goalReached", "INFEASIBLE", "above", "touch", "stable", "stableOn", "poseEq", "partOf"]
    w = domain.world
    for x, o in w.objects.items():
        if o.init_support in w.objects:
            facts.add(f"(covered {o.init_support})")
    # a surface of capacity 1 (place: capacity) stays covered while an object rests on it
    single = set(getattr(domain.options, "single_surfaces", ()))
    for x, o in w.objects.items():
        if o.init_support in single:
            facts.add(f"(covered {o.init_support})")
    facts.update(f"(is_surface {s})" for s, v in w.surfaces.items()
                 if v.placeable and s not in single)
    start = "\n".join(sorted(facts))
    # the constants the START_STATE facts name must be declared before it (rai's FOL parser)
    constants = [*grippers, *w.objects, *(s for s in w.surfaces if w.surfaces[s].placeable)]
    return "\n".join([
        "QUIT", "WAIT", "ANY", "Terminate", "",
        "FOL_World{", "  hasWait=false", "  gamma = 1.", "  stepCost = 1.", "  timeCost = 0.", "}",
        "", *symbols, "", *constants, "",
        "START_STATE {", start, "}", "",
        "REWARD {", "}", "",
        f"DecisionRule {pick} {{",
        "  Obj, From, Hand,",
        "  { (is_gripper Hand)", "    (on From Obj)", "    (busy Hand)!", "    (covered Obj)!",
        "    (canPick Hand Obj) }",
        "  { (on From Obj)!", "    (covered From)!", "    (on Hand Obj)", "    (busy Hand)",
        "    (held Obj)", "    (touch Hand Obj)", "    (stable Hand Obj) }",
        "}", "",
        "DecisionRule place_straightOn {",
        "  Obj, Hand, To,",
        "  { (is_gripper Hand)", "    (on Hand Obj)", "    (covered To)!", "    (held To)!",
        "    (canPlace Hand Obj To) }",
        "  { (on Hand Obj)!", "    (busy Hand)!", "    (held Obj)!", "    (touch Hand Obj)!",
        "    (stable Hand Obj)!", "    (on To Obj)", "    (covered To)", "    (stableOn To Obj) }",
        "}", "",
        "DecisionRule handover {",
        "  Obj, From, To,",
        "  { (is_gripper From)", "    (is_gripper To)", "    (on From Obj)", "    (busy To)!",
        "    (canHand From To Obj) }",
        "  { (on From Obj)!", "    (busy From)!", "    (touch From Obj)!", "    (stable From Obj)!",
        "    (on To Obj)", "    (busy To)", "    (touch To Obj)", "    (stable To Obj) }",
        "}", "",
        "# the goal (rai 0.4.2's terminal condition takes a single literal)",
        "Rule reachGoal {",
        "  { " + "\n    ".join(_goal_literals(domain)) + " }",
        "  { (goalReached) }",
        "}", "",
        "# a surface takes any number of objects: only blocks stay covered",
        "Rule uncoverSurfaces {",
        "  X,",
        "  { (is_surface X)", "    (covered X) }",
        "  { (covered X)! }",
        "}", "",
    ])


# -- rai's answer back ----------------------------------------------------------------------------

def rai_plan_to_ours(domain, decisions, grippers: dict[str, str]) -> list[str]:
    """Our PNTC plan of rai's decisions (``[['pick_touch', 'B', 'table', 'Q_gripper'], ...]``):
    the parent of each object is tracked so that a pick names the place it leaves (``B_init``
    while the object has not moved). Raises :class:`InputError` for a decision it cannot map."""
    parent = {x: f"{x}_init" for x in domain.world.objects}
    plan = []
    for i, d in enumerate(decisions):
        d = [str(s) for s in d]
        if not d:
            continue
        act = d[0]
        try:
            if act in PICKS.values():
                x, r = d[1], grippers[d[3]]
                plan.append(f"pick {x} {r} {parent[x]}")
                parent[x] = r
            elif act == "place_straightOn":
                x, r, s = d[1], grippers[d[2]], d[3]
                plan.append(f"place {x} {r} {s}")
                parent[x] = s
            elif act == "handover":
                x, r1, r2 = d[1], grippers[d[2]], grippers[d[3]]
                plan.append(f"handover {x} {r1} {r2}")
                parent[x] = r2
            else:
                raise KeyError(act)
        except (KeyError, IndexError):
            raise InputError("a decision of rai's plan that has no operator here",
                             field=f"plan[{i}]", value=d) from None
    return plan
