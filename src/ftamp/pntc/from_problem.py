"""From a problem file's :class:`~ftamp.scene.Problem` to the PNTC world and domain."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ftamp.errors import ProblemFileError
from ftamp.pntc.domain import Domain, DomainOptions
from ftamp.pntc.world import MovableObject, Obstacle, RobotEntity, Surface, World
from ftamp.robots import RobotModel, climber, mobile_panda, panda, two_ended
from ftamp.robots.collision_model import urdf_collision_bodies

__all__ = ["world_from_problem", "domain_from_problem"]


def _se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())


def _robot(spec, source) -> RobotEntity:
    base = spec.base.matrix()
    if spec.kind == "panda":
        model = panda(spec.name, _se3(base))
        q = np.asarray(spec.q_home if spec.q_home is not None else model.home, dtype=float)
        mobile = False
    elif spec.kind == "mobile_panda":
        kw = {}
        if spec.base_limits is not None:
            (x0, x1), (y0, y1) = spec.base_limits
            kw = {"x_limits": (x0, x1), "y_limits": (y0, y1)}
        # the planar joints start at the world origin, at the base's height
        model = mobile_panda(spec.name, pin.SE3(np.eye(3), np.array([0.0, 0.0, base[2, 3]])), **kw)
        yaw = float(np.arctan2(base[1, 0], base[0, 0]))
        arm = np.asarray(spec.q_home, dtype=float) if spec.q_home is not None else model.home[3:]
        q = np.concatenate([[base[0, 3], base[1, 3], yaw], arm])
        mobile = True
    elif spec.kind == "two_ended":
        from ftamp.errors import RobotModelError
        try:
            te = (climber(spec.name) if spec.urdf is None
                  else two_ended(spec.urdf, spec.name, spec.ends))
        except RobotModelError as e:
            raise ProblemFileError(str(e), source=source, field=f"robots.{spec.name}.ends",
                                   value=list(spec.ends)) from None
        model = te.anchored_at(spec.anchor_end, _se3(base))
        q = np.asarray(spec.q_home if spec.q_home is not None else model.home, dtype=float)
        if q.size != model.nq:
            raise ProblemFileError(f"q_init needs {model.nq} values", source=source,
                                   field=f"robots.{spec.name}.q_init", value=q.tolist())
        # the end frames are contact pads beyond the end links' bodies: nothing is exempt
        return RobotEntity(spec.name, model, np.clip(q, model.lower, model.upper), False,
                           hand_bodies=(), mount_bodies=(), two_ended=te,
                           anchor_end=spec.anchor_end, anchor_pose=base.copy())
    else:
        model = RobotModel.from_urdf(spec.urdf, spec.name, _se3(base),
                                     gripper_frame=spec.gripper_frame,
                                     collision_bodies=urdf_collision_bodies(spec.urdf))
        q = np.asarray(spec.q_home if spec.q_home is not None else model.home, dtype=float)
        mobile = False
    if model.nq == 0:
        raise ProblemFileError("the robot has no movable joint", source=source,
                               field=f"robots.{spec.name}.urdf", value=spec.urdf)
    if q.size != model.nq:
        raise ProblemFileError(f"q_init needs {model.nq} values", source=source,
                               field=f"robots.{spec.name}.q_init", value=q.tolist())
    q = np.clip(q, model.lower, model.upper)
    # a fixed arm's link0/link1 sit on the surface it is mounted on; a mobile base drives on the
    # floor, so every one of its bodies is checked against tables and obstacles
    mount = () if mobile else RobotEntity.mount_bodies
    if spec.kind != "urdf":
        return RobotEntity(spec.name, model, q, mobile, mount_bodies=mount)
    # a URDF robot: the bodies on its gripper frame touch what it holds (a planar disc that
    # grasps by touch); it is mounted on nothing
    hand = tuple(b.name for b in model.collision_bodies if model.gripper_frame in (b.frame, b.link))
    return RobotEntity(spec.name, model, q, mobile, hand_bodies=hand, mount_bodies=())


def _rgba(c, default):
    if c is None:
        return default
    c = tuple(float(v) for v in c)
    return c + (1.0,) if len(c) == 3 else c


def world_from_problem(problem) -> World:
    src = problem.source
    robots = {r.name: _robot(r, src) for r in problem.robots}
    surfaces = {s.name: Surface(s.name, s.shape(), s.pose.matrix(), s.placeable,
                                _rgba(s.color, (0.8, 0.8, 0.8, 1.0))) for s in problem.surfaces}
    obstacles = {o.name: Obstacle(o.name, o.shape(), o.pose.matrix(), _rgba(o.color, (0.4, 0.4, 0.4, 1.0)))
                 for o in problem.obstacles}
    objects = {}
    for o in problem.objects:
        objects[o.name] = MovableObject(
            o.name, o.kind, o.shape(), problem.initial_world_pose(o.name), o.init_parent,
            tuple(problem.grasp_models(o.name)), _rgba(o.color, (0.9, 0.3, 0.2, 1.0)),
            shape_offset=None if not o.is_capsule else o.shape_offset())
    st = problem.settings
    return World(robots, surfaces, obstacles, objects, margin=st.collision_margin,
                 placement=st.placement, stability_margin=st.stability_margin)


def domain_from_problem(problem, world: World | None = None) -> Domain:
    world = world or world_from_problem(problem)
    acts = {a.name: a for a in problem.actions}
    push_pairs: tuple = ()
    if "push" in acts:
        # pushable: the action's objects (balls and blocks; sticks are tools), default every ball;
        # tools: the action's sticks, default every stick
        pa = acts["push"]
        kinds = {o.name: o.kind for o in problem.objects}
        objs = pa.objects if pa.objects is not None else tuple(n for n, k in kinds.items() if k == "ball")
        tools = pa.tools if pa.tools is not None else tuple(n for n, k in kinds.items() if k == "stick")
        for i, o in enumerate(objs):
            if kinds.get(o) == "stick":
                raise ProblemFileError("a stick is a tool, it cannot be pushed", source=problem.source,
                                       field=f"actions.push.objects[{i}]", value=o)
        if not tools:
            raise ProblemFileError("the push action needs a stick (tools)", source=problem.source,
                                   field="actions.push.tools", value=[], has_value=True)
        push_pairs = tuple((o, tuple(tools)) for o in objs)

    def allows(action: str, robot: str, obj: str) -> bool:
        a = acts.get(action)
        return a is not None and a.allows(robot, obj)

    place = acts.get("place")
    singles, caps = [], dict(place.capacity or ()) if place is not None else {}
    for name, n in caps.items():
        if n != 1:
            raise ProblemFileError("only capacity 1 is supported", source=problem.source,
                                   field=f"actions.place.capacity.{name}", value=n)
        if name in world.surfaces:
            singles.append(name)
    move = acts.get("move")
    bases = ()
    if move is not None:
        bases = tuple(r for r, e in world.robots.items() if e.mobile and move.allows(r))
    pick = acts.get("pick")
    climb = acts.get("climb")
    climbers: tuple = ()
    if climb is not None:
        climbers = tuple((r, climb.targets) for r, e in world.robots.items()
                         if e.two_ended is not None and climb.allows(r))
    opts = DomainOptions(climbers=climbers, actions=tuple(acts), allows=allows,
                         pick_stacks=pick is not None and pick.stacks,
                         place_targets=None if place is None else place.targets,
                         single_surfaces=tuple(singles), moving_bases=bases,
                         push_pairs=push_pairs)
    goal = dict(problem.goal.parents_dict())
    goal.update({f"robot_{r}": v for r, v in problem.goal.robots_dict().items()})
    return Domain(world, goal, opts)
