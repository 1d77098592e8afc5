"""Checks of a problem's initial state, run by ``ftamp check`` and before every solve.

A problem file can load (every field well formed) and still start in a state no plan can leave:
the solvers require every pair of bodies that must not touch to keep the problem's
``settings.collision_margin`` at every keyframe, the first one included, so such a problem
would only come back as "every task plan is geometrically infeasible" after a long search.
:func:`inspect_initial_state` finds these before any search:

* ``clearance`` — two objects closer than the collision margin, or an object closer than it to
  a surface or obstacle it does not rest on (an object touches its ``init_parent``: allowed;
  the loader already refuses a placement that intersects it by more than 1 mm);
* ``robot_clearance`` — a robot's collision meshes (the convex hulls of its URDF collision
  geometry at ``q_init``) closer than the margin to a surface, an obstacle, an object or another
  robot. A fixed robot's ``mount_bodies`` (the Panda's link0 and link1) stand on the surface
  they are mounted on and are not checked against static bodies by the solvers, so they are
  reported only when they sink into one (a base inside a table);
* ``joint_limit`` — ``q_init`` (for a mobile base: x, y, yaw, then the arm) outside the robot
  model's joint limits (the world model would clip it silently).

A goal naming a non-placeable surface, an unknown entity or an intersecting initial placement
is already refused when the file is loaded (:class:`~ftamp.errors.ProblemFileError`).

:func:`check_initial_state` raises :class:`InitialStateError` (an
:class:`~ftamp.errors.InputError`: exit code 2 on the command line) naming both bodies and the
distance against the margin. Like the validator, this shares no code with the solvers'
constraint evaluation: distances come from coal on the primitive shapes and on the robots' mesh
hulls (:mod:`ftamp.validate.geometry_checks`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ftamp.errors import InputError
from ftamp.geometry.distance import sphere_bound
from ftamp.geometry.shapes import Box
from ftamp.validate.geometry_checks import RobotMeshes, inv, shape_distance

__all__ = ["Finding", "InitialStateError", "InitialStateReport", "check_initial_state",
           "inspect_initial_state"]

#: distances within this of the margin are not findings (the solvers' own tolerance is larger)
SLACK = 1e-6
#: a mount body (robot base) deeper than this inside a static body is a finding [m]
MOUNT_PENETRATION = 1e-3
#: the mount surface: its top face within this of the mount link's origin [m] (as the validator)
MOUNT_HEIGHT = 0.02


@dataclass(frozen=True)
class Finding:
    """One problem of the initial state. ``kind``: ``clearance``, ``robot_clearance`` or
    ``joint_limit``; ``entities`` the two bodies (or the robot and its joint); ``value`` the
    distance [m] (or the joint value [rad / m]); ``limit`` the margin (or the joint's limits);
    ``field`` where to fix it in the problem file (``objects[2].init_pose``)."""

    kind: str
    entities: tuple[str, ...]
    value: float
    limit: float | tuple[float, float]
    message: str
    field: str | None = None

    def __str__(self) -> str:
        return f"[{self.kind}] {self.message}"


@dataclass(frozen=True)
class InitialStateReport:
    """What :func:`inspect_initial_state` found: ``ok`` when nothing."""

    problem: str
    source: str | None
    margin: float
    findings: tuple[Finding, ...]
    checked: dict[str, int] = field(default_factory=dict)
    time_s: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.findings

    def raise_for_findings(self) -> "InitialStateReport":
        """Raise :class:`InitialStateError` when there is a finding; return self otherwise."""
        if self.findings:
            raise InitialStateError(self)
        return self

    def lines(self) -> list[str]:
        """One line per finding (none when ok)."""
        return [str(f) for f in self.findings]

    def __str__(self) -> str:
        where = f" ({self.source})" if self.source else ""
        if self.ok:
            n = sum(self.checked.values())
            return (f"ok: {self.problem}{where}: initial state clear "
                    f"({n} checks, collision margin {_mm(self.margin)})")
        head = (f"{self.problem}{where}: {len(self.findings)} problem"
                f"{'s' if len(self.findings) != 1 else ''} in the initial state")
        return "\n".join([head] + ["  " + s for s in self.lines()])


class InitialStateError(InputError):
    """A problem whose initial state no plan can start from (``report``: the findings)."""

    def __init__(self, report: InitialStateReport, *, limit: int = 10) -> None:
        self.report = report
        first = report.findings[0]
        shown = [str(f) for f in report.findings[:limit]]
        more = len(report.findings) - len(shown)
        msg = ("infeasible initial state (no plan can start from it): " + "; ".join(shown)
               + (f"; and {more} more (see `ftamp check`)" if more > 0 else ""))
        super().__init__(msg, source=report.source, field=first.field)


def _mm(d: float) -> str:
    return f"{d * 1e3:.1f} mm"


def _pair_message(a: str, ka: str, b: str, kb: str, d: float, margin: float) -> str:
    what = f"'{a}' ({ka}) and '{b}' ({kb})"
    how = (f"intersect by {_mm(-d)}" if d < 0 else f"are {_mm(d)} apart")
    return f"{what} {how}; the collision margin is {_mm(margin)}"


# ----------------------------------------------------------------------------------------------

def _world(problem):
    from ftamp.pntc.from_problem import world_from_problem

    return world_from_problem(problem)


def _raw_q(spec, entity) -> np.ndarray:
    """The robot's initial configuration as the file gives it (before any clipping)."""
    if spec.q_home is None:
        return np.asarray(entity.q_init, dtype=float)
    arm = np.asarray(spec.q_home, dtype=float)
    if spec.kind == "mobile_panda":
        base = spec.base.matrix()
        return np.concatenate([[base[0, 3], base[1, 3], math.atan2(base[1, 0], base[0, 0])], arm])
    return arm


class _Inspector:
    def __init__(self, problem, world) -> None:
        self.p, self.w = problem, world
        self.margin = float(world.margin)
        self.findings: list[Finding] = []
        self.checked: dict[str, int] = {}
        self.obj_field = {o.name: f"objects[{i}].init_pose" for i, o in enumerate(problem.objects)}
        self.robot_index = {r.name: i for i, r in enumerate(problem.robots)}
        self.static = ([(n, "surface", s.shape, s.pose) for n, s in world.surfaces.items()]
                       + [(n, "obstacle", o.shape, o.pose) for n, o in world.obstacles.items()])

    def count(self, key: str, n: int = 1) -> None:
        self.checked[key] = self.checked.get(key, 0) + n

    def add(self, *args, **kw) -> None:
        self.findings.append(Finding(*args, **kw))

    def run(self) -> None:
        self.joint_limits()
        self.objects()
        self.robots()

    # -- q_init within the joint limits ---------------------------------------------------------
    def joint_limits(self) -> None:
        for spec in self.p.robots:
            ent = self.w.robots[spec.name]
            m = ent.model
            q = _raw_q(spec, ent)
            i = self.robot_index[spec.name]
            for j in range(min(len(q), m.nq)):
                self.count("joint_limits")
                lo, hi = float(m.lower[j]), float(m.upper[j])
                if q[j] < lo - 1e-9 or q[j] > hi + 1e-9:
                    jn = m.joint_names[j]
                    arm = j - 3 if spec.kind == "mobile_panda" else j
                    fld = (f"robots[{i}].base" if arm < 0 else f"robots[{i}].q_init[{arm}]"
                           if spec.q_init is not None else f"robots[{i}]")
                    self.add("joint_limit", (spec.name, jn), float(q[j]), (lo, hi),
                             f"'{spec.name}' (robot) joint {jn} starts at {q[j]:.4f}, outside its "
                             f"limits [{lo:.4f}, {hi:.4f}]", fld)

    # -- objects vs objects and static bodies ------------------------------------------------------
    def _object_geometry(self):
        names = list(self.w.objects)
        shapes, poses = [], []
        for x in names:
            o = self.w.objects[x]
            T = o.init_pose if o.shape_offset is None else o.init_pose @ o.shape_offset
            shapes.append(o.shape)
            poses.append(T)
        return names, shapes, poses

    def objects(self) -> None:
        names, shapes, poses = self._object_geometry()
        n = len(names)
        if not n:
            return
        m = self.margin
        C = np.array([T[:3, 3] for T in poses]).reshape(n, 3)
        r = np.array([s.bounding_radius for s in shapes])
        supports = {x: self.w.objects[x].init_support for x in names}
        # object pairs: bounding spheres closer than the margin (a k-d tree for many objects)
        if n > 300:
            from scipy.spatial import cKDTree

            cand = cKDTree(C).query_pairs(2.0 * float(r.max()) + m + SLACK, output_type="ndarray")
        else:
            cand = np.argwhere(np.triu(np.ones((n, n), dtype=bool), 1))
        if len(cand):
            a, b = cand[:, 0], cand[:, 1]
            cand = cand[np.linalg.norm(C[a] - C[b], axis=1) - r[a] - r[b] < m]
        for a, b in sorted(map(tuple, cand.tolist())):
            xa, xb = names[a], names[b]
            if supports[xa] == xb or supports[xb] == xa:
                continue   # one rests on the other: touching is the point
            self.count("object_pairs")
            d = shape_distance(shapes[a], poses[a], shapes[b], poses[b])
            if d < m - SLACK:
                self.add("clearance", (xa, xb), d, m,
                         _pair_message(xa, "object", xb, "object", d, m), self.obj_field[xb])
        # objects vs surfaces and obstacles (except the support each rests on)
        for s, kind, shape, T in self.static:
            if isinstance(shape, Box):
                lb = sphere_bound(C, r, T[:3, :3][None], T[:3, 3][None], shape.half_extents[None],
                                  np.ones(n, dtype=bool), np.zeros(n))
            else:
                lb = np.linalg.norm(C - T[:3, 3], axis=1) - r - shape.bounding_radius
            for i in np.nonzero(lb < m)[0].tolist():
                x = names[i]
                if supports[x] == s:
                    continue
                self.count("object_static_pairs")
                d = shape_distance(shapes[i], poses[i], shape, T)
                if d < m - SLACK:
                    self.add("clearance", (x, s), d, m,
                             _pair_message(x, "object", s, kind, d, m), self.obj_field[x])

    # -- robots at q_init ------------------------------------------------------------------------
    def _mount_surfaces(self, ent) -> set[str]:
        """Surfaces a fixed robot stands on: the top face within MOUNT_HEIGHT of the origin of
        its first mount body, the origin over the face (the validator's rule)."""
        if ent.mobile:
            return set()
        mm = ent.model
        frames = [b for b in ent.mount_bodies if mm.model.existFrame(b)]
        if not frames:
            return set()
        o = mm.fk(ent.q_init).frame_matrix(frames[0])[:3, 3]
        out = set()
        for s, surf in self.w.surfaces.items():
            lo = inv(surf.pose) @ np.append(o, 1.0)
            h = 0.5 * np.asarray(surf.shape.size)
            if (abs(lo[2] - h[2]) <= MOUNT_HEIGHT and abs(lo[0]) <= h[0] + 1e-3
                    and abs(lo[1]) <= h[1] + 1e-3):
                out.add(s)
        return out

    def robots(self) -> None:
        m = self.margin
        obj_names, obj_shapes, obj_poses = self._object_geometry()
        others = ([(s, kind, shape, T) for s, kind, shape, T in self.static]
                  + [(x, "object", sh, T) for x, sh, T in zip(obj_names, obj_shapes, obj_poses)])
        for r, ent in self.w.robots.items():
            i = self.robot_index[r]
            fld = f"robots[{i}].base"
            mount = self._mount_surfaces(ent)
            mount_links = set() if ent.mobile else set(ent.mount_bodies)
            if not others:
                continue
            md = ent.model.mesh_distances(ent.q_init, [(sh, T) for _, _, sh, T in others],
                                          exact_below=m + 0.05)
            links = md.links
            for j, (name, kind, _, _) in enumerate(others):
                self.count("robot_pairs")
                static = kind != "object"
                worst = None
                for g, ln in enumerate(links):
                    d = float(md.d[g, j])
                    if static and ln in mount_links:
                        if name in mount:
                            continue   # the base stands on it
                        bad = d < -MOUNT_PENETRATION
                    else:
                        bad = d < m - SLACK
                    if bad and (worst is None or d < worst[0]):
                        worst = (d, ln)
                if worst is not None:
                    d, ln = worst
                    self.add("robot_clearance", (r, name), d, m,
                             _pair_message(r, f"robot, link {ln}", name, kind, d, m),
                             fld if kind != "object" else self.obj_field[name])
        robots = list(self.w.robots)
        if len(robots) < 2:
            return
        meshes = {r: RobotMeshes(self.w.robots[r].model) for r in robots}
        posed = {r: meshes[r].transforms(self.w.robots[r].q_init) for r in robots}
        for a in range(len(robots)):
            for b in range(a + 1, len(robots)):
                ra, rb = robots[a], robots[b]
                self.count("robot_robot_pairs")
                d = meshes[ra].distances_to(posed[ra], meshes[rb], posed[rb], exact_below=m + 0.05)
                ga, gb = np.unravel_index(int(np.argmin(d)), d.shape)
                dmin = float(d[ga, gb])
                if dmin < m - SLACK:
                    self.add("robot_clearance", (ra, rb), dmin, m,
                             _pair_message(ra, f"robot, link {meshes[ra].links[ga]}", rb,
                                           f"robot, link {meshes[rb].links[gb]}", dmin, m),
                             f"robots[{self.robot_index[rb]}].base")


def inspect_initial_state(problem, world=None) -> InitialStateReport:
    """Every problem of ``problem``'s initial state (see the module docstring); ``world``: its
    :class:`~ftamp.pntc.world.World` when already built. Never raises on a finding."""
    t0 = time.perf_counter()
    world = world if world is not None else _world(problem)
    ins = _Inspector(problem, world)
    ins.run()
    return InitialStateReport(problem=problem.name, source=problem.source, margin=ins.margin,
                              findings=tuple(ins.findings), checked=dict(ins.checked),
                              time_s=time.perf_counter() - t0)


def check_initial_state(problem, world=None) -> InitialStateReport:
    """:func:`inspect_initial_state`, raising :class:`InitialStateError` (an InputError naming
    the file, the bodies and the distance against the margin) when it finds anything."""
    return inspect_initial_state(problem, world).raise_for_findings()
