"""Franka Emika Panda (example-robot-data URDF), fixed or on a planar mobile base.

* ``q`` = the 7 arm joints (``panda(...)``) or ``[x, y, θ] + 7 arm joints`` (``mobile_panda``).
  The finger joints are locked at ``finger_opening`` (default 0.04 m each, fully open).
* Gripper frame: ``panda_hand_tcp`` (0.1034 m in front of the flange ``panda_hand``).
* Collision bodies (11): one capsule per arm link (link0…link7, :data:`PANDA_CAPSULES`), fitted
  offline with :func:`ftamp.robots.collision_model.fit_capsule` to the vertices of the URDF
  collision meshes (convex hulls, ≤152 vertices), endpoints rounded to 0.1 mm and the radius
  recomputed exactly and rounded *up* to 1 mm (≥0.5 mm margin); bloat over the meshes is
  ≈1.5–2 cm. One box each for the hand and the two fingers (:data:`PANDA_BOXES`). The hand's is
  the bounding box in the link frame of its mesh (102 vertices), grown by 0.1 mm and rounded
  outwards to 0.1 mm (:func:`ftamp.robots.collision_model.fit_box`): 63.6 × 204.7 × 92.2 mm,
  its bottom (the finger side) 3.7 cm above the tool point ``panda_hand_tcp``. A finger's is the
  smallest box with edges rounded by :data:`FINGER_ROUNDING` (8 mm) that contains its four URDF
  collision boxes by 0.1 mm (:func:`ftamp.robots.collision_model.fit_rounded_box`): 28.6 ×
  32.7 × 60.8 mm, its tip 12.8 mm beyond the tool point. The rounding is for the optimiser: a
  finger sliding past a neighbouring block along a sharp edge gets a contact normal that jumps
  between faces, and single starts of lab_3's handover plan ended stuck against such an edge
  (3 of 10 feasible with sharp finger boxes, 10 of 10 rounded). The capsules the boxes replace
  reached 2.2 cm above and 16.9 mm beyond the tool point: with a 1 cm collision margin a top
  grasp 2 cm deep put the palm into the held object, and the fingertips stayed off a table only
  for grasps more than 2.7 cm above it (small boxes at the edge of the workspace could not be
  picked).
  Tests sample the mesh vertices and triangle points at random configurations and check they
  lie inside (tests/robots/test_collision_model.py, tests/robots/test_finger_model.py).
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pinocchio as pin

from ftamp.errors import RobotModelError
from ftamp.geometry.se3 import as_se3
from ftamp.robots.collision_model import CollisionBody, box_between, capsule_between
from ftamp.robots.model import RobotModel, load_urdf

__all__ = ["FINGER_ROUNDING", "PANDA_BOXES", "PANDA_CAPSULES", "PANDA_HOME", "mobile_panda", "panda", "panda_collision_bodies",
           "panda_package_dir", "panda_urdf_path"]

#: (link, segment start, segment end, radius) in the link frame; see the module docstring.
PANDA_CAPSULES: tuple[tuple[str, tuple[float, float, float], tuple[float, float, float], float], ...] = (
    ("panda_link0", (-0.0019, -0.0, 0.0522), (-0.0562, -0.0001, 0.0143), 0.106),
    ("panda_link1", (0.0, -0.0534, 0.0007), (0.0002, -0.002, -0.1417), 0.077),
    ("panda_link2", (-0.0001, 0.0018, 0.0536), (-0.0004, -0.1421, 0.0001), 0.077),
    ("panda_link3", (0.0019, -0.0027, -0.0842), (0.0829, 0.0426, 0.0004), 0.07),
    ("panda_link4", (0.0012, -0.0011, 0.0432), (-0.0821, 0.0836, -0.0009), 0.07),
    ("panda_link5", (-0.0002, 0.0637, 0.0035), (0.0002, 0.0103, -0.2451), 0.068),
    ("panda_link6", (0.0213, 0.0106, 0.0042), (0.0855, 0.0078, -0.0005), 0.076),
    ("panda_link7", (-0.005, -0.0052, 0.073), (0.0325, 0.034, 0.0818), 0.05),
)

#: [m] edge radius of the finger boxes (see the module docstring)
FINGER_ROUNDING = 0.008

#: (link, lower corner, upper corner, edge rounding) of the hand's and each finger's box in the
#: link frame (z: towards the tool point, which is at z = 0.1034 in the hand frame and z = 0.045
#: in the finger frames); see the module docstring
PANDA_BOXES: tuple[tuple[str, tuple[float, float, float], tuple[float, float, float], float], ...] = (
    ("panda_hand", (-0.0318, -0.1041, -0.0261), (0.0318, 0.1006, 0.0661), 0.0),
    ("panda_leftfinger", (-0.0143, -0.0034, -0.003), (0.0143, 0.0293, 0.0578), FINGER_ROUNDING),
    ("panda_rightfinger", (-0.0143, -0.0293, -0.003), (0.0143, 0.0034, 0.0578), FINGER_ROUNDING),
)

#: Franka's "ready" configuration of the 7 arm joints.
PANDA_HOME = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])

_FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
_CAPSULE_FINGER_OPENING = 0.04  # the finger capsules are in finger frames: valid for any opening


def panda_package_dir() -> Path:
    """``…/site-packages/cmeel.prefix/share`` (the URDF's ``package://`` root)."""
    candidates = [Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share",
                  Path(pin.__file__).resolve().parents[4] / "share"]
    for c in candidates:
        if (c / "example-robot-data").is_dir():
            return c
    raise RobotModelError("example-robot-data not found (pip install example-robot-data)",
                          source=str(candidates[0]), field="package_dirs")


def panda_urdf_path() -> Path:
    return panda_package_dir() / "example-robot-data/robots/panda_description/urdf/panda.urdf"


def panda_collision_bodies(prefix: str = "") -> list[CollisionBody]:
    """The 8 capsules of :data:`PANDA_CAPSULES` and the 3 boxes (hand, fingers) of
    :data:`PANDA_BOXES` as collision bodies on the link frames (in that order)."""
    out = []
    for link, a, b, r in PANDA_CAPSULES:
        T, cap = capsule_between(a, b, r)
        out.append(CollisionBody(name=prefix + link, frame=prefix + link, local_pose=T, shape=cap,
                                 link=prefix + link))
    for link, lo, hi, rounding in PANDA_BOXES:
        T, box = box_between(lo, hi, rounding)
        out.append(CollisionBody(name=prefix + link, frame=prefix + link, local_pose=T, shape=box,
                                 link=prefix + link))
    return out


def _check_opening(finger_opening: float) -> float:
    v = float(finger_opening)
    if not 0.0 <= v <= 0.04:
        raise RobotModelError("finger opening must be in [0, 0.04] m", source="panda",
                              field="finger_opening", value=finger_opening)
    return v


def panda(name: str = "panda", base_pose=None, *, finger_opening: float = 0.04) -> RobotModel:
    """Fixed-base Panda, 7 arm joints, fingers locked at ``finger_opening`` (each, metres)."""
    v = _check_opening(finger_opening)
    path = panda_urdf_path()
    return RobotModel.from_urdf(path, name, base_pose, locked_joints={j: v for j in _FINGERS},
                                package_dirs=[panda_package_dir()], gripper_frame="panda_hand_tcp",
                                collision_bodies=panda_collision_bodies(), home=PANDA_HOME)


def mobile_panda(name: str = "mobile_panda", base_pose=None, *,
                 x_limits: tuple[float, float] = (-5.0, 5.0),
                 y_limits: tuple[float, float] = (-5.0, 5.0),
                 theta_limits: tuple[float, float] = (-2 * np.pi, 2 * np.pi),
                 mount_pose=None, finger_opening: float = 0.04,
                 base_velocity: float = 1.0) -> RobotModel:
    """Panda on a planar base: ``q = [x, y, θ, arm joints 1..7]`` (nq = 10, all Euclidean).

    ``base_pose`` places the base's zero configuration in the world (x, y move along its own
    x/y axes, θ turns about its z axis); ``mount_pose`` is the arm's ``panda_link0`` relative to
    the turning frame ``base_link`` (identity by default). Limits of the base joints come from
    the arguments; the base has no collision body of its own.
    """
    v = _check_opening(finger_opening)
    for field_name, lim in (("x_limits", x_limits), ("y_limits", y_limits),
                            ("theta_limits", theta_limits)):
        if not (len(lim) == 2 and float(lim[0]) < float(lim[1])):
            raise RobotModelError("limits must be (lower, upper) with lower < upper",
                                  source="mobile_panda", field=field_name, value=lim)
    arm, arm_geom, src = load_urdf(panda_urdf_path(), [panda_package_dir()])
    base = pin.Model()
    parent = 0
    joints = []
    for jname, jmodel, lim in (("base_x", pin.JointModelPX(), x_limits),
                               ("base_y", pin.JointModelPY(), y_limits),
                               ("base_theta", pin.JointModelRZ(), theta_limits)):
        parent = base.addJoint(parent, jmodel, pin.SE3.Identity(), jname, np.array([1e3]),
                               np.array([float(base_velocity)]), np.array([float(lim[0])]),
                               np.array([float(lim[1])]))
        base.appendBodyToJoint(parent, pin.Inertia.Zero(), pin.SE3.Identity())
        joints.append(parent)
    fid = base.addFrame(pin.Frame("base_link", joints[-1], pin.SE3.Identity(), pin.FrameType.BODY))
    mount = pin.SE3.Identity() if mount_pose is None else as_se3(mount_pose)
    model, geom = pin.appendModel(base, arm, pin.GeometryModel(), arm_geom, fid, mount)
    home = np.concatenate([np.zeros(3), PANDA_HOME])
    return RobotModel.from_pinocchio(model, geom, name, base_pose, source=src + " (+ planar base)",
                                     locked_joints={j: v for j in _FINGERS},
                                     gripper_frame="panda_hand_tcp",
                                     collision_bodies=panda_collision_bodies(), home=home,
                                     package_dirs=[str(panda_package_dir())])
