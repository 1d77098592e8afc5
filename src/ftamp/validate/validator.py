"""Independent validation of a :class:`~ftamp.solution.Solution` against its :class:`Domain`.

The validator shares no code with the solvers' constraint evaluation (it never imports
``ftamp.constraints``, ``ftamp.nlp`` nor ``ftamp.pntc.builder``). From the solution's keyframes
and waypoints alone it recomputes, with fresh forward kinematics (pinocchio) and coal:

1. **discrete** — the plan replays on ``domain.task`` (``ftamp.symbolic.validate_plan``), reaches
   the goal, and ``solution.states`` equal the replayed states (kinds ``plan``, ``goal``,
   ``states``);
2. **objects** at every keyframe k, with p = parent of X in state k:
   p = ``X_init``: the world pose equals the initial pose (``init_pose``); p a robot: a valid
   grasp of one of ``obj.grasps`` in the gripper frame (``grasp``); p a surface or block: a stable
   placement on its top face (``placement``); and for k ≥ 1, the world pose at k equals the one
   obtained through the parent of state k−1 (static parent: unchanged; robot or block parent:
   unchanged relative pose). This is kinematic consistency at switches and constancy between
   them (``pose_continuity``);
3. **joint limits** of every keyframe and waypoint (``joint_limit``), and every robot starting
   at its ``q_init``: keyframe 0 within ``start`` of it, max over joints (``start``);
4. **collisions** (``collision``) with the URDF meshes' convex hulls, at every keyframe and along
   every phase at ``substeps`` linear joint-space sub-steps between consecutive waypoints, held
   objects moving rigidly with the gripper;
5. **pushes along phases** (``push``): an object pushed by a stick during a phase rests on the
   surface it slides on (upright, bottom on the top face, centre over it) at every waypoint —
   its contact with that surface is allowed, so the collision check alone would not see it
   sink into it or be lifted;
6. **stability** of the stacks at every keyframe (:mod:`ftamp.validate.stability`, its own
   centre-of-mass computation from the world poses): the centre of mass of every object and
   all resting on it, projected along gravity onto the top face of what it rests on. The worst
   margin (metres inside the face, negative: it topples) is ``metrics["min_stability_margin"]``
   for every solution, where it is in ``metrics["min_stability_at"]``; when the problem asks
   for ``placement: stable`` a stack outside its support's face by more than ``tol.stability``
   is a violation (``stability``) — not the problem's own initial stacks (every member at its
   initial location), which the plan does not build;
7. **trajectory boundaries** (``trajectory_boundary``): a phase's first waypoint equals keyframe
   k−1, its last keyframe k; **joint steps** (``joint_step``): no joint moves more than
   ``max_joint_step`` (default :data:`DEFAULT_MAX_JOINT_STEP` = 0.5 rad, metres for a mobile
   base's x, y) between two consecutive waypoints — the collision checks between waypoints
   interpolate linearly, which only means something for small steps. The largest step is
   reported in ``metrics["max_joint_step"]``; ``max_joint_step=None`` turns the check off.

Malformed solutions (wrong lengths, NaN, missing robots in a phase) give ``structure``
violations; a solution of another problem (other robot or object names) raises
:class:`~ftamp.errors.InputError`.

Allowed contacts (not reported):
* a held object vs the ``hand_bodies`` (fingers) of the robot holding it — the palm is checked;
* an object vs its support (the parent surface/block; ``init_support`` while at ``X_init``);
* at a switch keyframe, and within the first (last) ``contact_waypoints`` waypoints of a phase
  that starts (ends) at a switch of X: X vs the hand of the robot that released (picks) it —
  every geometry rigidly attached to the gripper frame's joint plus ``hand_bodies`` — and vs its
  previous (next) support;
* a robot's ``mount_bodies`` vs the surface it stands on (a surface whose top face is within
  2 cm of the mount link's origin and under it, at ``q_init``).
Robot self-collision is not checked (the Panda meshes touch at the joints).

Two-ended robots (``kind: two_ended``; ``climb``): the validator derives where each one stands
from the replayed states and the keyframes alone — at the start its standing end is at the
robot's initial pose; at a keyframe where ``anchor_R`` changes, the new standing end's world
pose is the forward kinematics of the keyframe's configuration through the previous stance;
afterwards it moves with its support (unchanged on a static one). At every keyframe after a
climb the standing end must be flat on its support's top face (``stance``: its frame's z axis
within ``placement_angle`` of the face normal, its origin within ``placement_height`` of the
face and over it). Every pose, grasp and collision of the robot at a keyframe (and in the phase
that follows it) is computed from that stance: the chain rooted at the standing end
(``RobotModel`` of :mod:`ftamp.robots.two_ended`), placed at the stance's world pose.

Distances are exact (coal on the convex hulls) below ``EXACT_BELOW``; a pair whose bounding
spheres (for a box: the box itself against the mesh's sphere) are farther apart is not sent to
coal, and the reported minimum distances are exact only when under that value.
"""

from __future__ import annotations

import logging
import math
import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ftamp.errors import InputError
from ftamp.parallel import fork_map
from ftamp.solution import Solution, SolveStatus, pose7_to_matrix
from ftamp.symbolic import validate_plan
from ftamp.geometry.distance import sphere_bound
from ftamp.geometry.shapes import Box, Sphere
from ftamp.validate.geometry_checks import (RobotMeshes, check_grasp, check_placement, inv,
                                            pose_error, shape_distance)
from ftamp.validate.stability import stack_margins

__all__ = ["stances", "DEFAULT_MAX_JOINT_STEP", "ValidationTolerances", "Violation", "ValidationReport",
           "validate_solution", "KINDS"]

#: pairs the bounding spheres prove at least this far apart [m] are not measured exactly
EXACT_BELOW = 0.1

#: default bound of one joint's change between consecutive waypoints [rad; m for a mobile
#: base's x, y]: the collision checks between waypoints interpolate linearly (``substeps``), so
#: a larger step is a motion nobody checked. Measured (fnpp_trng, seed 0, the default 20
#: waypoints per phase): the largest steps of the solutions are 0.048 (pick_place), 0.124
#: (two_robot_stack), 0.122 (lab_1), 0.235 (field_1, mobile), 0.216 (field_3), 0.176 (lab_3),
#: 0.146 (blocks_1), 0.136 (hanoi_0), 0.105 (work_1), 0.103 (push_1): the bound is twice the
#: largest. Coarser trajectories come close to it (``SolverConfig(waypoints=5)``: 0.23 on
#: pick_place, 0.44 on two_robot_stack); validate those with a larger bound or ``None``.
DEFAULT_MAX_JOINT_STEP = 0.5

log = logging.getLogger(__name__)


def _distance_bounds(geometry, T: np.ndarray, ia: np.ndarray, ib: np.ndarray) -> np.ndarray:
    """Lower bounds of the distances of the entity pairs (ia[n], ib[n]), entities of
    ``geometry = (is box, half extents, bounding radius)`` at world poses ``T`` (N×4×4): a box
    against the other's bounding sphere (the distance from its centre to the box minus its
    radius), else the two bounding spheres."""
    box, half, rad = geometry
    bi = np.where(box[ib], ib, ia)          # the box side (B if a box, else A)
    oi = np.where(box[ib], ia, ib)          # ... against the other's bounding sphere
    return sphere_bound(T[oi, :3, 3], rad[oi], T[bi, :3, :3], T[bi, :3, 3], half[bi], box[bi],
                        rad[bi])

#: every violation kind the validator reports
KINDS = ("structure", "status", "plan", "goal", "states", "init_pose", "pose_continuity", "grasp",
         "placement", "stability", "push", "joint_limit", "start", "collision", "trajectory_boundary",
         "joint_step", "stance", "check_error")


@dataclass(frozen=True)
class ValidationTolerances:
    """Tolerances of the validator (metres, radians)."""

    pose_pos: float = 1e-3            #: object pose equalities (init, continuity), translation
    pose_rot: float = 1e-2            #: ... and rotation angle
    grasp_opening: float = 0.08       #: Panda hand: largest object width between the fingers
    grasp_axis_angle: float = 0.05    #: fingers vs object axis, approach vs −z (top grasp)
    grasp_inside_margin: float = 0.005  #: tool point inside the object box shrunk by this
    grasp_center: float = 0.01        #: tool point within this of the middle between the fingers
    touch: float = 3e-3               #: touch grasp: |signed distance| of the tool point
    placement_angle: float = 0.02     #: object z vs support z
    placement_height: float = 2e-3    #: gap between the object's bottom and the top face
    placement_com: float = 1e-3       #: centre of mass outside the top face by at most this
    stability: float = 1e-3           #: a stack's centre of mass outside its support's face by at most this
    joint_limit: float = 1e-4         #: beyond a joint limit by at most this
    boundary: float = 1e-3            #: |first/last waypoint − keyframe| (max over joints)
    start: float = 1e-3               #: |keyframe 0 − q_init| (max over joints)
    penetration: float = 2e-3         #: signed distance below −penetration is a collision
    substeps: int = 4                 #: linear sub-steps per waypoint interval (collisions)
    contact_waypoints: int = 3        #: waypoints at a phase end where switch contacts are allowed
    #: a larger waypoint-to-waypoint step of one joint is reported (None: not checked)
    max_joint_step: float | None = DEFAULT_MAX_JOINT_STEP

    def __post_init__(self) -> None:
        for name, v in self.__dict__.items():
            if v is None:
                continue
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise InputError("tolerance must be a finite number >= 0", field=f"tol.{name}", value=v)
        if int(self.substeps) < 1:
            raise InputError("needs at least one sub-step", field="tol.substeps", value=self.substeps)


@dataclass(frozen=True)
class Violation:
    """One failed check. ``step``: keyframe index (for a phase: the keyframe it ends at; for
    ``plan``: the index of the plan step). ``waypoint``: the fractional waypoint index inside the
    phase where it is worst (None at keyframes). ``magnitude``: the excess over the tolerance
    (metres / radians; penetration depth for collisions)."""

    kind: str
    step: int | None
    entities: tuple[str, ...]
    magnitude: float
    message: str
    waypoint: float | None = None

    def __str__(self) -> str:
        where = "" if self.step is None else f" step {self.step}"
        if self.waypoint is not None:
            where += f" waypoint {self.waypoint:g}"
        ents = ",".join(self.entities)
        return f"[{self.kind}]{where} ({ents}) {self.magnitude:.3g}: {self.message}"


@dataclass(frozen=True)
class ValidationReport:
    ok: bool
    violations: list[Violation]
    checked: dict[str, int]
    metrics: dict[str, object] = field(default_factory=dict)  #: max_joint_step, min distances
    time_s: float = 0.0

    def kinds(self) -> set[str]:
        return {v.kind for v in self.violations}

    def of_kind(self, kind: str) -> list[Violation]:
        return [v for v in self.violations if v.kind == kind]

    def __str__(self) -> str:
        head = "VALID" if self.ok else f"INVALID ({len(self.violations)} violations)"
        lines = [f"{head} in {self.time_s:.2f} s"]
        lines.append("checked: " + ", ".join(f"{k}={v}" for k, v in sorted(self.checked.items())))
        if self.metrics:
            lines.append("metrics: " + ", ".join(
                f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in sorted(self.metrics.items())))
        lines += ["  " + str(v) for v in self.violations]
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (f"ValidationReport(ok={self.ok}, violations={len(self.violations)}, "
                f"kinds={sorted(self.kinds())})")


def validate_solution(domain, solution: Solution, tol: ValidationTolerances = ValidationTolerances(),
                      *, workers: int = 1) -> ValidationReport:
    """Check ``solution`` against ``domain`` (see the module docstring); never raises on a bad
    solution, only on misuse (:class:`InputError` naming the field). ``workers`` > 1: the
    trajectory phases' geometric checks in that many forked processes (the same report)."""
    t0 = time.perf_counter()
    v = _Validator(domain, solution, tol, workers)
    v.run()
    return ValidationReport(ok=not v.violations, violations=v.violations, checked=dict(v.checked),
                            metrics=v.metrics, time_s=time.perf_counter() - t0)


# ----------------------------------------------------------------------------------------------
def _support_pose(world, poses: dict, sup: str) -> np.ndarray:
    """World 4×4 of a surface's or a block's centre frame (a block: from the keyframe's poses)."""
    if sup in world.surfaces:
        return world.surfaces[sup].pose
    T = poses[sup]
    off = world.objects[sup].shape_offset
    return T if off is None else T @ off


def stances(world, states, Q, P) -> list[dict[str, tuple[str, str, np.ndarray | None]]]:
    """Where each two-ended robot stands at each keyframe, from the states and the keyframes
    alone: ``{R: (standing end, support or R_init, world 4×4 of the end's frame)}``, the pose
    None while R stands where it started (its model has that pose built in). At a keyframe
    where ``anchor_R`` changes, the new end's pose is the forward kinematics of that keyframe's
    configuration through the previous stance; afterwards it moves with its support.

    ``states``: the replayed states; ``Q``, ``P``: per keyframe, ``{robot: q}`` and
    ``{object: world 4×4}``."""
    out: list[dict] = []
    for k in range(len(Q)):
        st = {}
        for r, e in world.robots.items():
            if e.two_ended is None:
                continue
            s = states[k]
            sup, end = s.get(f"anchor_{r}", f"{r}_init"), s.get(f"foot_{r}", e.anchor_end)
            if sup == f"{r}_init":
                st[r] = (end, sup, None)
                continue
            pend, psup, pW = out[k - 1][r] if k > 0 else (e.anchor_end, f"{r}_init", None)
            if (sup, end) != (psup, pend):      # a climb: the new end, through the old stance
                model = e.model if pW is None else e.two_ended.models[pend]
                T = model.fk(Q[k][r]).frame_matrix(end)
                W = T if pW is None else pW @ T
            elif sup in world.objects:           # moves with its support
                W = _support_pose(world, P[k], sup) @ inv(_support_pose(world, P[k - 1], sup)) @ pW
            else:
                W = pW
            st[r] = (end, sup, W)
        out.append(st)
    return out


def _finite(a) -> bool:
    try:
        return bool(np.all(np.isfinite(np.asarray(a, dtype=float))))
    except (TypeError, ValueError):
        return False


class _Validator:
    def __init__(self, domain, sol, tol: ValidationTolerances, workers: int = 1) -> None:
        if not hasattr(domain, "world") or not hasattr(domain, "task"):
            raise InputError("expected a ftamp.pntc.Domain", field="domain", value=type(domain).__name__)
        if not isinstance(sol, Solution):
            raise InputError("expected a ftamp.solution.Solution", field="solution",
                             value=type(sol).__name__)
        if not isinstance(tol, ValidationTolerances):
            raise InputError("expected ValidationTolerances", field="tol", value=type(tol).__name__)
        self.dom, self.sol, self.tol = domain, sol, tol
        self.w = domain.world
        self.violations: list[Violation] = []
        self.checked: Counter = Counter()
        self.metrics: dict = {}
        self.workers = max(1, int(workers))
        self._check_names()

    # -- misuse -------------------------------------------------------------------------------
    def _check_names(self) -> None:
        for k, kf in enumerate(self.sol.keyframes):
            if not isinstance(kf, dict):
                continue
            for key, want in (("robots", set(self.w.robots)), ("objects", set(self.w.objects))):
                got = kf.get(key)
                if isinstance(got, dict) and set(got) != want:
                    raise InputError(f"the solution's {key} are not those of this problem "
                                     f"(expected {sorted(want)}); a solution of another problem?",
                                     field=f"keyframes[{k}].{key}", value=sorted(got))
        for i, tr in enumerate(self.sol.trajectories):
            if isinstance(tr, dict) and not set(tr) <= set(self.w.robots):
                raise InputError("unknown robots in a trajectory; a solution of another problem?",
                                 field=f"trajectories[{i}]", value=sorted(set(tr) - set(self.w.robots)))
        varnames = {x.name for x in self.dom.task.variables}
        for k, s in enumerate(self.sol.states):
            if isinstance(s, dict) and set(s) - varnames:
                raise InputError("unknown state variables; a solution of another problem?",
                                 field=f"states[{k}]", value=sorted(set(s) - varnames))

    def add(self, kind, step, entities, magnitude, message, waypoint=None) -> None:
        self.violations.append(Violation(kind, step, tuple(entities), float(magnitude), message, waypoint))

    # -- driver -------------------------------------------------------------------------------
    def run(self) -> None:
        sol = self.sol
        if sol.status != SolveStatus.SOLVED:
            self.add("status", None, (), 0.0, f"solution status is {sol.status!r}, not 'solved'")
        states = self._section(self.check_discrete)
        if states is None:
            return
        self.S = states
        if not self._section(self.parse_keyframes):
            return
        self._section(self.setup_geometry)
        self._section(self.check_stances)
        self._section(self.check_objects)
        self._section(self.check_stability)
        self._section(self.check_keyframe_limits)
        self._section(self.check_start)
        self._section(self.check_keyframe_collisions)
        self._section(self.check_trajectories)

    def _section(self, fn):
        try:
            return fn()
        except Exception as e:  # a bug or an unforeseen malformation: data, not an exception
            log.exception("validator check %s failed", fn.__name__)
            self.add("check_error", None, (), math.inf, f"{fn.__name__} could not run: {e!r}")
            return None

    # -- 1. discrete ----------------------------------------------------------------------------
    def check_discrete(self):
        sol, task = self.sol, self.dom.task
        plan = sol.plan
        if not isinstance(plan, list) or not all(isinstance(a, str) for a in plan):
            self.add("structure", None, (), 0.0, "plan must be a list of operator names")
            return None
        pv = validate_plan(task, plan)
        self.checked["plan_steps"] += len(plan)
        if not pv.valid:
            if pv.failed_step is not None and pv.failed_step < len(plan):
                self.add("plan", pv.failed_step, (plan[pv.failed_step],), 1.0, pv.reason)
            else:
                self.add("goal", len(plan), (), 1.0, pv.reason)
        replay = [self.dom.state_dict(s) for s in pv.states]
        given = sol.states
        if len(given) != len(plan) + 1:
            self.add("states", None, (), abs(len(given) - len(plan) - 1),
                     f"{len(given)} states for a plan of {len(plan)} steps (needs {len(plan) + 1})")
        for k in range(min(len(given), len(replay))):
            s = given[k]
            if not isinstance(s, dict):
                self.add("states", k, (), 1.0, "state is not a mapping")
                continue
            bad = sorted(var for var, val in replay[k].items() if s.get(var) != val)
            self.checked["states"] += 1
            if bad:
                self.add("states", k, bad, len(bad), "state differs from the replayed plan: " + ", ".join(
                    f"{var}={s.get(var)!r} (replay {replay[k][var]!r})" for var in bad))
        # modes for the geometry: the solution's own states when well formed, else the replay
        ok_given = len(given) == len(sol.keyframes) and all(
            isinstance(s, dict) and all(s.get(f"parent_{x}") in self.dom.parent_values(x)
                                        for x in self.w.objects) for s in given)
        if ok_given:
            return [dict(s) for s in given]
        if len(replay) == len(sol.keyframes):
            return replay
        self.add("structure", None, (), abs(len(sol.keyframes) - len(replay)),
                 f"{len(sol.keyframes)} keyframes but no usable state sequence of that length "
                 f"({len(given)} states given, {len(replay)} replayed); geometric checks skipped")
        return None

    # -- parsing --------------------------------------------------------------------------------
    def parse_keyframes(self) -> bool:
        self.Q: list[dict[str, np.ndarray]] = []
        self.P: list[dict[str, np.ndarray]] = []
        good = True
        for k, kf in enumerate(self.sol.keyframes):
            qs, ps = {}, {}
            for r, ent in self.w.robots.items():
                q = (kf.get("robots") or {}).get(r) if isinstance(kf, dict) else None
                if q is None or not _finite(q) or np.asarray(q, dtype=float).shape != (ent.nq,):
                    self.add("structure", k, (r,), 0.0, f"keyframe {k}: configuration of {r} missing, "
                             f"not finite or not of size {ent.nq}")
                    good = False
                    continue
                qs[r] = np.asarray(q, dtype=float)
            for x in self.w.objects:
                p = (kf.get("objects") or {}).get(x) if isinstance(kf, dict) else None
                if (p is None or not _finite(p) or np.asarray(p, dtype=float).shape != (7,)
                        or np.linalg.norm(np.asarray(p, dtype=float)[3:]) < 1e-6):
                    self.add("structure", k, (x,), 0.0, f"keyframe {k}: pose of {x} missing or not a "
                             "finite [x, y, z, qw, qx, qy, qz]")
                    good = False
                    continue
                ps[x] = pose7_to_matrix(p)
            self.Q.append(qs)
            self.P.append(ps)
        if not self.sol.keyframes:
            self.add("structure", None, (), 0.0, "no keyframes")
            good = False
        return good

    # -- geometry setup -------------------------------------------------------------------------
    def setup_geometry(self) -> None:
        w = self.w
        self.gripper = {r: e.gripper_frame for r, e in w.robots.items()}
        self.hand = {}
        self.wrist = {}
        for r, e in w.robots.items():
            m = e.model
            links = {m.model.frames[go.parentFrame].name for go in m.collision_model.geometryObjects}
            ends = list(e.ends) or ([e.gripper_frame] if e.gripper_frame else [])
            gjs = {m.model.frames[m.frame_id(f)].parentJoint for f in ends}
            wrist = {ln for ln in links if m.model.existFrame(ln)
                     and m.model.frames[m.model.getFrameId(ln)].parentJoint in gjs}
            self.hand[r] = set(e.hand_bodies)
            self.wrist[r] = wrist | set(e.hand_bodies)
        self.mount = {}
        for r, e in w.robots.items():
            self.mount[r] = set()
            m = e.model
            frames = [b for b in e.mount_bodies if m.model.existFrame(b)]
            if not frames:
                continue
            o = m.fk(e.q_init).frame_matrix(frames[0])[:3, 3]
            for s, surf in w.surfaces.items():
                lo = inv(surf.pose) @ np.append(o, 1.0)
                h = 0.5 * np.asarray(surf.shape.size)
                if abs(lo[2] - h[2]) <= 0.02 and abs(lo[0]) <= h[0] + 1e-3 and abs(lo[1]) <= h[1] + 1e-3:
                    self.mount[r].add(s)
        self.meshes = {r: RobotMeshes(e.model) for r, e in w.robots.items()} if len(w.robots) > 1 else {}
        self._stance_meshes: dict = {}
        # until check_stances runs: every robot as it starts
        self.stance = [{r: (e.model, None) for r, e in w.robots.items()} for _ in self.Q]
        self.static = [(s, surf.shape, surf.pose) for s, surf in w.surfaces.items()]
        self.static += [(o, ob.shape, ob.pose) for o, ob in w.obstacles.items()]
        self._ent_geom = None
        self._excl_cache: dict = {}   # (id of an exclusion table, robot, entities) -> (table, mask)

    def parent(self, k: int, x: str) -> str:
        return self.S[k][f"parent_{x}"]

    def support_of(self, x: str, p: str) -> str | None:
        """The surface/block X rests on when its parent value is ``p`` (None when held)."""
        if p == f"{x}_init":
            return self.w.objects[x].init_support
        if p in self.w.robots:
            return None
        return p

    def is_stick(self, p: str) -> bool:
        return p in self.w.objects and self.w.objects[p].kind == "stick"

    def sliding_surface(self, k: int, x: str) -> str | None:
        """While X is pushed by a stick (its parent), the support it rests on just before the
        push started (walking back through the states)."""
        j = k
        while j >= 0 and self.is_stick(self.parent(j, x)):
            j -= 1
        return None if j < 0 else self.support_of(x, self.parent(j, x))

    def slides_on(self, x: str, sup: str, poses: dict[str, np.ndarray]):
        """Placement check of a pushed X (world poses ``poses``) on the surface or block ``sup``
        it slides on; a ball may roll (no upright test)."""
        w, tol, obj = self.w, self.tol, self.w.objects[x]
        if sup in w.surfaces:
            size, Ts = w.surfaces[sup].shape.size, w.surfaces[sup].pose
        else:
            size, Ts = w.support_shape(sup).size, self.shape_pose(sup, poses[sup])
        return check_placement(obj.shape, self.shape_pose(x, poses[x]), size, Ts,
                               angle=np.pi if isinstance(obj.shape, Sphere) else tol.placement_angle,
                               height=tol.placement_height, com=tol.placement_com,
                               upright_pose=poses[x])

    def shape_pose(self, x: str, T: np.ndarray) -> np.ndarray:
        off = self.w.objects[x].shape_offset
        return T if off is None else T @ off

    def gripper_pose(self, r: str, q, k: int) -> np.ndarray:
        """World pose of r's gripper at q, standing as at keyframe k (a two-ended robot: its
        free end)."""
        model, W = self.stance[k][r]
        T = model.fk(q).frame_matrix(model.gripper_frame or self.gripper[r])
        return T if W is None else W @ T

    # -- two-ended robots: where they stand -----------------------------------------------------
    def check_stances(self) -> None:
        """For every two-ended robot and keyframe: the model rooted at its standing end and
        that end's world pose (:func:`stances`); ``stance`` violations where it is not flat on
        its support."""
        tol = self.tol
        for k, st in enumerate(stances(self.w, self.S, self.Q, self.P)):
            for r, (end, sup, W) in st.items():
                e = self.w.robots[r]
                if W is None:
                    continue
                self.stance[k][r] = (e.two_ended.models[end], W)
                self.checked["stances"] += 1
                L = inv(_support_pose(self.w, self.P[k], sup)) @ W
                half = 0.5 * np.asarray(self.w.support_shape(sup).size)
                pad = 0.5 * max(e.two_ended.pad)     # the pad inside the face, however turned
                tilt = float(np.arccos(np.clip(L[2, 2], -1.0, 1.0)))
                dz = abs(L[2, 3] - half[2])
                out = max(abs(L[0, 3]) - (half[0] - pad), abs(L[1, 3]) - (half[1] - pad), 0.0)
                if tilt > tol.placement_angle or dz > tol.placement_height or out > tol.placement_com:
                    self.add("stance", k, (r, sup), max(tilt - tol.placement_angle,
                                                         dz - tol.placement_height, out, 0.0),
                             f"{r} stands on {end} on {sup}: tilted {np.degrees(tilt):.2f} deg, "
                             f"{dz * 1e3:.1f} mm off the top face, its pad {out * 1e3:.1f} mm "
                             "outside it")

    def carried_poses(self, k0: int, qs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """World poses of all objects with the robots at ``qs``, every object keeping its pose
        relative to its parent of state ``k0`` (static parents: unchanged)."""
        out: dict[str, np.ndarray] = {}
        grip_k0 = {}

        def pose(x, depth=0):
            if x in out:
                return out[x]
            p = self.parent(k0, x)
            Tk = self.P[k0][x]
            if p in self.w.robots:
                if p not in grip_k0:
                    grip_k0[p] = self.gripper_pose(p, self.Q[k0][p], k0)
                T = self.gripper_pose(p, qs[p], k0) @ inv(grip_k0[p]) @ Tk
            elif p in self.w.objects and depth < len(self.w.objects):
                T = pose(p, depth + 1) @ inv(self.P[k0][p]) @ Tk
            else:
                T = Tk
            out[x] = T
            return T

        for x in self.w.objects:
            pose(x)
        return out

    # -- 2. objects -----------------------------------------------------------------------------
    def check_objects(self) -> None:
        tol, w = self.tol, self.w
        for k in range(len(self.P)):
            for x, obj in w.objects.items():
                p = self.parent(k, x)
                T = self.P[k][x]
                if p == f"{x}_init":
                    self.checked["init_poses"] += 1
                    dp, dr = pose_error(T, obj.init_pose)
                    if dp > tol.pose_pos or dr > tol.pose_rot:
                        self.add("init_pose", k, (x,), max(dp - tol.pose_pos, dr - tol.pose_rot, 0),
                                 f"{x} is at its initial location but {dp * 1e3:.1f} mm / "
                                 f"{np.degrees(dr):.2f} deg away from its initial pose")
                elif p in w.robots:
                    self.checked["grasps"] += 1
                    G = self.gripper_pose(p, self.Q[k][p], k)
                    res, _ = check_grasp(obj.grasps, obj.shape, self.shape_pose(x, T), G,
                                         opening=tol.grasp_opening, axis_angle=tol.grasp_axis_angle,
                                         inside_margin=tol.grasp_inside_margin, center=tol.grasp_center,
                                         touch=tol.touch)
                    if not res.ok:
                        self.add("grasp", k, (x, p), res.magnitude, f"{x} held by {p}: no valid grasp "
                                 f"of {list(obj.grasps)}: {res.reason}")
                elif self.is_stick(p):
                    # pushed: in contact with the stick and still resting on the surface it slides on
                    self.checked["pushes"] += 1
                    d = shape_distance(w.objects[p].shape, self.shape_pose(p, self.P[k][p]), obj.shape,
                                       self.shape_pose(x, T))
                    if abs(d) > tol.touch:
                        self.add("push", k, (x, p), abs(d) - tol.touch,
                                 f"{x} pushed by {p}: not in contact (signed distance {d * 1e3:+.1f} mm)")
                    sup = self.sliding_surface(k, x)
                    if sup is not None:
                        res = self.slides_on(x, sup, self.P[k])
                        if not res.ok:
                            self.add("push", k, (x, sup), res.magnitude,
                                     f"{x} pushed by {p}: left the surface {sup}: {res.reason}")
                else:
                    self.checked["placements"] += 1
                    if p in w.surfaces:
                        size, Ts = w.surfaces[p].shape.size, w.surfaces[p].pose
                    else:
                        size, Ts = w.support_shape(p).size, self.shape_pose(p, self.P[k][p])
                    res = check_placement(obj.shape, self.shape_pose(x, T), size, Ts,
                                          angle=tol.placement_angle, height=tol.placement_height,
                                          com=tol.placement_com, upright_pose=T)
                    if not res.ok:
                        self.add("placement", k, (x, p), res.magnitude,
                                 f"{x} on {p}: not a stable placement: {res.reason}")
            if k == 0:
                continue
            expect = self.carried_poses(k - 1, self.Q[k])
            for x in w.objects:
                self.checked["continuity"] += 1
                dp, dr = pose_error(self.P[k][x], expect[x])
                if dp > tol.pose_pos or dr > tol.pose_rot:
                    p0, p1 = self.parent(k - 1, x), self.parent(k, x)
                    how = (f"its parent stays {p0}" if p0 == p1 else f"its parent switches {p0} -> {p1}")
                    self.add("pose_continuity", k, (x, p0), max(dp - tol.pose_pos, dr - tol.pose_rot, 0),
                             f"{x}: {how}, but its world pose is {dp * 1e3:.1f} mm / "
                             f"{np.degrees(dr):.2f} deg from the pose through {p0} at keyframe {k - 1}")

    # -- stability of the stacks --------------------------------------------------------------
    def check_stability(self) -> None:
        margins = stack_margins(self.w, self.S, self.P)
        self.checked["stacks"] += len(margins)
        if not margins:
            return
        worst = min(margins, key=lambda m: m.margin)
        self.metrics["min_stability_margin"] = float(worst.margin)
        self.metrics["min_stability_at"] = (f"step {worst.step}: {','.join(worst.members)} on "
                                            f"{worst.support}")
        if getattr(self.w, "placement", "centre") != "stable":
            return
        for m in margins:
            if m.margin < -self.tol.stability and not m.initial:
                self.add("stability", m.step, m.members + (m.support,), -m.margin - self.tol.stability,
                         f"{','.join(m.members)} on {m.support}: the centre of mass is "
                         f"{-m.margin * 1e3:.1f} mm outside {m.support}'s top face (it topples)")

    # -- 3. joint limits ------------------------------------------------------------------------
    def _limits(self, r: str, q: np.ndarray, step: int, waypoint=None) -> None:
        m = self.w.robots[r].model
        self.checked["joint_limit_configs"] += 1
        over = np.maximum(m.lower - q, q - m.upper)
        for j in np.nonzero(over > self.tol.joint_limit)[0]:
            where = "keyframe" if waypoint is None else f"waypoint {waypoint} of the phase to keyframe"
            self.add("joint_limit", step, (r, m.joint_names[j]), over[j],
                     f"{r}.{m.joint_names[j]} = {q[j]:.4f} outside [{m.lower[j]:.4f}, {m.upper[j]:.4f}] "
                     f"at {where} {step}", waypoint)

    def check_keyframe_limits(self) -> None:
        for k, qs in enumerate(self.Q):
            for r, q in qs.items():
                self._limits(r, q, k)

    def check_start(self) -> None:
        """Every robot starts at its initial configuration (keyframe 0 = ``q_init``)."""
        if not self.Q:
            return
        for r, q in self.Q[0].items():
            q0 = np.asarray(self.w.robots[r].q_init, dtype=float)
            self.checked["start_configs"] += 1
            dq = np.abs(q - q0)
            j = int(np.argmax(dq))
            if dq[j] > self.tol.start:
                jn = self.w.robots[r].model.joint_names[j]
                self.add("start", 0, (r, jn), dq[j] - self.tol.start,
                         f"{r} does not start at its q_init: keyframe 0 has {jn} = {q[j]:.4f}, "
                         f"q_init {q0[j]:.4f} ({dq[j]:.4g} away; max over joints)")

    # -- 4. collisions ---------------------------------------------------------------------------
    def _exclusions(self, k_mode: int, switches: list[tuple[str, str | None, str | None]]):
        """Excluded (robot, entity) → links and entity pairs for the mode of state ``k_mode``;
        ``switches``: (object, previous parent, next parent) whose switch contacts are allowed."""
        links: dict[tuple[str, str], set[str]] = {}
        pairs: set[frozenset] = set()
        for r in self.w.robots:
            for s in self.mount[r]:
                links.setdefault((r, s), set()).update(self.w.robots[r].mount_bodies)
        for x in self.w.objects:
            p = self.parent(k_mode, x)
            if p in self.w.robots:
                links.setdefault((p, x), set()).update(self.hand[p])
            sup = self.support_of(x, p)
            if sup is not None:
                pairs.add(frozenset((x, sup)))
            if self.is_stick(p):  # pushed: touches the stick and slides on its surface
                slide = self.sliding_surface(k_mode, x)
                if slide is not None:
                    pairs.add(frozenset((x, slide)))
        for x, *ps in switches:
            for p in ps:
                if p is None:
                    continue
                if p in self.w.robots:
                    links.setdefault((p, x), set()).update(self.wrist[p])
                else:
                    sup = self.support_of(x, p)
                    if sup is not None:
                        pairs.add(frozenset((x, sup)))
        return links, pairs

    def _switched(self, k: int) -> list[tuple[str, str, str]]:
        """Objects whose parent changes at keyframe k: (X, parent at k−1, parent at k)."""
        if k <= 0 or k >= len(self.S):
            return []
        return [(x, self.parent(k - 1, x), self.parent(k, x)) for x in self.w.objects
                if self.parent(k - 1, x) != self.parent(k, x)]

    def _collide(self, qs, poses, links, pairs, record, k_stance: int = 0) -> None:
        """Distances of one configuration, the robots standing as at keyframe ``k_stance``;
        ``record(entities, distance, detail)`` per checked pair."""
        w = self.w
        objs = [(x, w.objects[x].shape, self.shape_pose(x, poses[x])) for x in w.objects]
        others = objs + self.static
        for r, q in qs.items():
            model, Wr = self.stance[k_stance][r]
            Wi = None if Wr is None else inv(Wr)    # the others in the standing end's frame
            md = model.mesh_distances(q, [(s, T if Wi is None else Wi @ T) for _, s, T in others],
                                      exact_below=EXACT_BELOW)
            D, geom_links = md.d, md.links
            # per entity, the closest geometry on a link not excluded for that pair
            d = np.where(self._excluded(r, geom_links, [name for name, _, _ in others], links),
                         np.inf, D)
            self.checked["collision_pairs"] += len(others)
            if not d.size:
                continue
            rows = d.argmin(axis=0)
            for j, (name, _, _) in enumerate(others):
                i = rows[j]
                if d[i, j] < np.inf:
                    record((r, name), D[i, j], geom_links[i])
        rs = list(qs)
        if len(rs) > 1:
            meshes = {r: self._meshes(r, k_stance) for r in rs}
            tfs = {r: meshes[r].transforms(qs[r], self.stance[k_stance][r][1]) for r in rs}  # PosedMeshes
            for a in range(len(rs)):
                for b in range(a + 1, len(rs)):
                    ra, rb = rs[a], rs[b]
                    d = meshes[ra].distances_to(tfs[ra], meshes[rb], tfs[rb],
                                                exact_below=EXACT_BELOW)
                    i, j = np.unravel_index(np.argmin(d), d.shape)
                    self.checked["collision_pairs"] += 1
                    record((ra, rb), d[i, j], f"{meshes[ra].links[i]}/{meshes[rb].links[j]}")
        cand = [(a, b) for a, (xa, _, _) in enumerate(objs) for b in range(a + 1, len(others))
                if frozenset((xa, others[b][0])) not in pairs]
        if not cand:
            return
        lbs = (None if EXACT_BELOW is None else
               _distance_bounds(self._entity_geometry(), np.array([T for _, _, T in others]),
                                np.array([a for a, _ in cand]), np.array([b for _, b in cand])))
        for n, (a, b) in enumerate(cand):
            (xa, sa, Ta), (xb, sb, Tb) = objs[a], others[b]
            self.checked["collision_pairs"] += 1
            far = lbs is not None and lbs[n] >= EXACT_BELOW
            record((xa, xb), float(lbs[n]) if far else shape_distance(sa, Ta, sb, Tb), "")

    def _excluded(self, r: str, geom_links: tuple[str, ...], names: list[str], links: dict
                  ) -> np.ndarray:
        """(geometries × entities) mask of the pairs that ``links`` excludes for robot ``r``
        (a geometry is excluded with its link); cached per exclusion table."""
        key = (id(links), r, tuple(names), id(geom_links))   # a stance's model has its own links
        got = self._excl_cache.get(key)
        if got is None or got[0] is not links or got[2] is not geom_links:
            m = np.zeros((len(geom_links), len(names)), dtype=bool)
            for j, name in enumerate(names):
                ex = links.get((r, name))
                if ex:
                    m[:, j] = [ln in ex for ln in geom_links]
            got = self._excl_cache[key] = (links, m, geom_links)
        return got[1]

    def _meshes(self, r: str, k: int) -> RobotMeshes:
        """The exact meshes of robot r standing as at keyframe k."""
        model = self.stance[k][r][0]
        if model is self.w.robots[r].model:
            return self.meshes[r]
        m = self._stance_meshes.get(id(model))
        if m is None:
            m = self._stance_meshes[id(model)] = RobotMeshes(model)
        return m

    def _entity_geometry(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(is a box, half extents, bounding radius) of the objects then the static bodies,
        in the order ``_collide`` lists them."""
        if self._ent_geom is None:
            shapes = [self.w.objects[x].shape for x in self.w.objects] + [s for _, s, _ in self.static]
            box = np.array([isinstance(s, Box) for s in shapes], dtype=bool)
            half = np.array([s.half_extents if isinstance(s, Box) else np.zeros(3)
                             for s in shapes]).reshape(-1, 3)
            rad = np.array([s.bounding_radius for s in shapes])
            self._ent_geom = (box, half, rad)
        return self._ent_geom

    def check_keyframe_collisions(self) -> None:
        pen = self.tol.penetration
        dmin = math.inf
        for k in range(len(self.Q)):
            links, pairs = self._exclusions(k, self._switched(k))
            found: dict = {}

            def record(ents, d, detail, found=found):
                nonlocal dmin
                dmin = min(dmin, d)
                if d < -pen and (ents not in found or d < found[ents][0]):
                    found[ents] = (d, detail)

            self.checked["keyframe_collision_configs"] += 1
            self._collide(self.Q[k], self.P[k], links, pairs, record, k)
            for ents, (d, detail) in found.items():
                self.add("collision", k, ents, -d, f"{' vs '.join(ents)} penetrate by {-d * 1e3:.1f} mm"
                         f" at keyframe {k}" + (f" ({detail})" if detail else ""))
        self.metrics["min_distance_keyframes"] = float(dmin)

    # -- 5. trajectories ----------------------------------------------------------------------------
    def check_trajectories(self) -> None:
        tr = self.sol.trajectories
        K = len(self.Q)
        if not tr:
            self.metrics["trajectories"] = "none (keyframes only)"
            return
        if len(tr) != K - 1:
            self.add("structure", None, (), abs(len(tr) - K + 1),
                     f"{len(tr)} trajectory phases for {K} keyframes (needs {K - 1}); trajectories skipped")
            return
        tol = self.tol
        max_step = 0.0
        dmin = math.inf
        geometry = []
        for k in range(1, K):
            phase = tr[k - 1]
            W = {}
            ok = isinstance(phase, dict)
            for r, e in self.w.robots.items():
                wp = phase.get(r) if ok else None
                if wp is None or not _finite(wp) or np.asarray(wp, dtype=float).ndim != 2 \
                        or np.asarray(wp, dtype=float).shape[1] != e.nq or len(wp) < 2:
                    self.add("structure", k, (r,), 0.0, f"phase to keyframe {k}: waypoints of {r} "
                             f"missing, not finite or not a (W>=2) x {e.nq} array")
                    ok = False
                    continue
                W[r] = np.asarray(wp, dtype=float)
            if not ok:
                continue
            if len({len(a) for a in W.values()}) != 1:
                self.add("structure", k, tuple(W), 0.0, f"phase to keyframe {k}: robots have different "
                         f"waypoint counts {[len(a) for a in W.values()]}")
                continue
            n = len(next(iter(W.values())))
            self.checked["trajectory_phases"] += 1
            for r, A in W.items():
                for end, kk, idx in (("first", k - 1, 0), ("last", k, n - 1)):
                    dq = float(np.max(np.abs(A[idx] - self.Q[kk][r])))
                    self.checked["trajectory_boundaries"] += 1
                    if dq > tol.boundary:
                        self.add("trajectory_boundary", k, (r,), dq - tol.boundary,
                                 f"{r}: {end} waypoint of the phase to keyframe {k} is {dq:.4g} rad "
                                 f"(max over joints) from keyframe {kk}", float(idx))
                for i in range(n):
                    self._limits(r, A[i], k, i)
                steps = np.max(np.abs(np.diff(A, axis=0)), axis=1)
                i = int(np.argmax(steps))
                max_step = max(max_step, float(steps[i]))
                if tol.max_joint_step is not None and steps[i] > tol.max_joint_step:
                    j = int(np.argmax(np.abs(A[i + 1] - A[i])))
                    self.add("joint_step", k, (r, self.w.robots[r].model.joint_names[j]),
                             steps[i] - tol.max_joint_step,
                             f"{r}: {self.w.robots[r].model.joint_names[j]} moves "
                             f"{steps[i]:.4g} rad between waypoints {i} and {i + 1} of the phase "
                             f"to keyframe {k} (more than max_joint_step "
                             f"{tol.max_joint_step:g})", float(i))
            geometry.append((k, W, n))
        # the geometric checks of the phases (pushes, meshes between waypoints: most of the
        # validator's time) are independent: forked workers may run them, merged in phase order
        order = sorted(range(len(geometry)), key=lambda i: -geometry[i][2])  # longest first
        res = dict(zip(order, fork_map(lambda i: self._phase_geometry(*geometry[i]), order,
                                       self.workers)))
        for i in range(len(geometry)):
            viol, checked, d = res[i]
            self.violations.extend(viol)
            self.checked.update(checked)
            dmin = min(dmin, d)
        self.metrics["max_joint_step"] = max_step
        self.metrics["min_distance_trajectories"] = float(dmin)

    def _phase_geometry(self, k: int, W: dict[str, np.ndarray], n: int):
        """(violations, check counts, smallest distance) of one phase's pushes and collisions,
        leaving this validator's own lists as they were."""
        n0, before = len(self.violations), self.checked.copy()
        try:
            self._phase_pushes(k, W, n)
            d = self._phase_collisions(k, W, n)
            checked = self.checked.copy()
            checked.subtract(before)
            return self.violations[n0:], +checked, d
        finally:
            del self.violations[n0:]
            self.checked = before

    def _phase_pushes(self, k: int, W: dict[str, np.ndarray], n: int) -> None:
        """A pushed object slides on its support at every waypoint of the phase (the collision
        check allows its contact with that surface, so only this check sees it sink or lift)."""
        w = self.w
        pushed = [(x, self.sliding_surface(k - 1, x)) for x in w.objects
                  if self.is_stick(self.parent(k - 1, x))]
        pushed = [(x, s) for x, s in pushed if s is not None]
        worst: dict[str, tuple[float, int, str]] = {}
        for i in range(n) if pushed else ():
            poses = self.carried_poses(k - 1, {r: A[i] for r, A in W.items()})
            for x, sup in pushed:
                res = self.slides_on(x, sup, poses)
                self.checked["push_waypoints"] += 1
                if not res.ok and res.magnitude > worst.get(x, (0.0,))[0]:
                    worst[x] = (res.magnitude, i, f"{res.reason}")
        for x, (mag, i, why) in worst.items():
            self.add("push", k, (x, self.sliding_surface(k - 1, x)), mag,
                     f"{x} pushed in the phase to keyframe {k}: left the surface it slides on at "
                     f"waypoint {i}: {why}", float(i))

    def _phase_collisions(self, k: int, W: dict[str, np.ndarray], n: int) -> float:
        tol = self.tol
        pen = tol.penetration
        c = tol.contact_waypoints
        sw_start = self._switched(k - 1)   # switches at the phase's first keyframe
        sw_end = self._switched(k)         # ... and at its last
        excl = {}
        for first in (False, True):
            for last in (False, True):
                sw = [(x, p0, p1) for x, p0, p1 in sw_start if first]
                # released/previous: the old parent; the new parent (the holder) keeps the fingers rule
                sw = [(x, p0, None if p1 in self.w.robots else p1) for x, p0, p1 in sw]
                sw += [(x, None, p1) for x, _, p1 in sw_end if last]
                excl[first, last] = self._exclusions(k - 1, sw)
        found: dict = {}
        dmin = math.inf
        S = tol.substeps
        ts = [i + s / S for i in range(n - 1) for s in range(S)] + [float(n - 1)]
        for t in ts:
            i = min(int(math.floor(t)), n - 2)
            a = t - i
            qs = {r: (1 - a) * A[i] + a * A[i + 1] for r, A in W.items()}
            poses = self.carried_poses(k - 1, qs)
            # contacts are allowed at the first / last c waypoints and on the way to the next
            # constrained one (motion between waypoints is linear: it leaves contact there)
            links, pairs = excl[t < c, t > n - 1 - c]

            def record(ents, d, detail):
                nonlocal dmin
                dmin = min(dmin, d)
                if d < -pen:
                    f = found.setdefault(ents, [d, t, detail, t, t])
                    if d < f[0]:
                        f[0], f[1], f[2] = d, t, detail
                    f[3], f[4] = min(f[3], t), max(f[4], t)

            self.checked["trajectory_collision_configs"] += 1
            self._collide(qs, poses, links, pairs, record, k - 1)
        for ents, (d, t, detail, t0, t1) in found.items():
            self.add("collision", k, ents, -d,
                     f"{' vs '.join(ents)} penetrate by up to {-d * 1e3:.1f} mm in the phase to keyframe "
                     f"{k}, waypoints {t0:g}..{t1:g}" + (f" ({detail})" if detail else ""), t)
        return dmin
