"""Offscreen PNG rendering of :class:`~ftamp.viz.snapshot.SceneSnapshot` with MuJoCo.

How a scene is drawn
--------------------
* MuJoCo is used as a renderer only: the model has no joints. Every robot geometry (the URDF
  *collision* geometry that pinocchio loaded: the Panda's convex-hull STL meshes and finger
  boxes) and every body of the snapshot is a geom on its own **mocap** body. The world pose of a
  robot geometry is computed with pinocchio (``oMi[parentJoint] · placement``) on the robot's own
  model, so reduced models (locked fingers), baked base poses and the mobile base need no special
  case. The mesh triangles are taken from the loaded coal geometry, so any mesh format pinocchio
  reads works (MuJoCo itself cannot read the Panda's ``.dae`` visual meshes).
* The compiled model is cached per *structure* (the robots' geometry and colours, the bodies'
  shapes and colours): rendering a sequence of keyframes of one scene compiles once and only
  writes the mocap poses per frame. Renderers (one GL context each) are cached per image size.
* Backend: ``MUJOCO_GL`` is respected when set. Otherwise the first call probes, in a short-lived
  subprocess, ``egl`` then ``osmesa`` and sets ``MUJOCO_GL`` to the first that renders (the
  choice must be made before :mod:`mujoco` is imported; it cannot change afterwards in a
  process). :func:`backend` tells which one is in use.
* Camera: :class:`Camera` (MuJoCo free camera: look-at point, distance, azimuth, elevation in
  degrees). By default one camera framing the bounding box of all snapshots of the call is used,
  so the frames of a sequence share the same view.

Rendering is not thread-safe (GL contexts are bound to the calling thread); call it from one
thread.
"""

from __future__ import annotations

import atexit
import logging
import os
import subprocess
import sys
import time
import weakref
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ftamp.errors import FtampError, InputError, InvalidValueError
from ftamp.geometry.shapes import Box, Capsule, Cylinder, Sphere, aabb
from ftamp.robots.model import RobotModel
from ftamp.viz.snapshot import SceneSnapshot

__all__ = ["Camera", "OffscreenGLError", "backend", "clear_render_cache", "default_camera",
           "render_arrays", "render_png", "render_stats"]

log = logging.getLogger(__name__)

_FOVY_DEG = 45.0
_BACKENDS = ("egl", "osmesa")
_PROBE_TIMEOUT_S = 60.0
_MAX_SCENES = 8
_MIN_SIZE, _MAX_SIZE = 16, 8192


class OffscreenGLError(FtampError, RuntimeError):
    """No offscreen OpenGL backend (EGL, OSMesa) can render in this process."""


@dataclass(frozen=True)
class Camera:
    """MuJoCo free camera: it looks at ``lookat`` (world, m) from ``distance`` (m).

    ``azimuth`` (deg) turns the viewing direction about world z (0: looking along +x, 90: along
    +y); ``elevation`` (deg) tilts it, negative looks down.
    """

    lookat: tuple[float, float, float]
    distance: float
    azimuth: float = 150.0
    elevation: float = -25.0

    def __post_init__(self) -> None:
        la = np.asarray(self.lookat, dtype=float).reshape(-1)
        if la.shape != (3,) or not np.all(np.isfinite(la)):
            raise InvalidValueError("camera lookat needs 3 finite entries", field="camera.lookat",
                                    value=self.lookat)
        object.__setattr__(self, "lookat", tuple(float(v) for v in la))
        for name in ("distance", "azimuth", "elevation"):
            v = float(getattr(self, name))
            if not np.isfinite(v):
                raise InvalidValueError("must be finite", field=f"camera.{name}",
                                        value=getattr(self, name))
            object.__setattr__(self, name, v)
        if self.distance <= 0.0:
            raise InvalidValueError("camera distance must be positive", field="camera.distance",
                                    value=self.distance)
        if not -90.0 <= self.elevation <= 90.0:
            raise InvalidValueError("camera elevation must be in [-90, 90] degrees",
                                    field="camera.elevation", value=self.elevation)


# ---------------------------------------------------------------------------------------------
# backend selection

_backend: str | None = None
_probe_report: list[str] = []

_PROBE = (
    "import mujoco\n"
    "m = mujoco.MjModel.from_xml_string('<mujoco><worldbody><light pos=\"0 0 2\"/>"
    "<geom type=\"sphere\" size=\"0.3\" rgba=\"1 0 0 1\"/></worldbody></mujoco>')\n"
    "d = mujoco.MjData(m); mujoco.mj_forward(m, d)\n"
    "r = mujoco.Renderer(m, 32, 32); r.update_scene(d); img = r.render(); r.close()\n"
    "assert img.shape == (32, 32, 3) and img.std() > 1.0, 'blank image'\n"
    "print('ok')\n"
)


def _probe(name: str) -> tuple[bool, str]:
    env = dict(os.environ, MUJOCO_GL=name, PYOPENGL_PLATFORM=name)
    try:
        p = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True,
                           text=True, timeout=_PROBE_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return False, f"{name}: probe timed out after {_PROBE_TIMEOUT_S:.0f} s"
    ok = p.returncode == 0 and p.stdout.strip().endswith("ok")
    tail = (p.stderr.strip().splitlines() or [""])[-1]
    return ok, f"{name}: {'ok' if ok else f'failed (rc={p.returncode}): {tail}'}"


def backend() -> str:
    """Name of the offscreen GL backend in use (``egl``, ``osmesa``, or the user's ``MUJOCO_GL``).

    Selects it on first call (see the module docstring); raises :class:`OffscreenGLError` when
    none works.
    """
    global _backend
    if _backend is not None:
        return _backend
    user = os.environ.get("MUJOCO_GL", "").strip().lower()
    if user:
        _backend = user
    elif "mujoco" in sys.modules:
        raise OffscreenGLError("mujoco was imported before ftamp.viz.render chose a backend and "
                               "MUJOCO_GL is not set; set MUJOCO_GL=egl (or osmesa) before "
                               "importing mujoco")
    else:
        _probe_report.clear()
        for name in _BACKENDS:
            ok, msg = _probe(name)
            _probe_report.append(msg)
            log.debug("GL backend probe %s", msg)
            if ok:
                os.environ["MUJOCO_GL"] = name
                os.environ.setdefault("PYOPENGL_PLATFORM", name)
                _backend = name
                break
        else:
            raise OffscreenGLError("no offscreen OpenGL backend works: " + "; ".join(_probe_report)
                                   + " (on Debian/Ubuntu: apt-get install libegl1 or libosmesa6)")
    log.info("offscreen GL backend: %s", _backend)
    return _backend


def _mujoco():
    name = backend()
    try:
        import mujoco
    except (ImportError, RuntimeError, OSError) as exc:  # e.g. an invalid MUJOCO_GL value
        raise OffscreenGLError(f"cannot import mujoco with MUJOCO_GL={name}: {exc}") from exc
    return mujoco


# ---------------------------------------------------------------------------------------------
# robot geometry

@dataclass(frozen=True, eq=False)
class _Part:
    """One robot geometry: a mesh (vertices, faces) or a primitive, on joint ``joint``."""

    name: str
    kind: str  # "mesh" | "box" | "sphere" | "capsule" | "cylinder"
    size: tuple[float, ...]
    joint: int
    placement: pin.SE3
    vertices: np.ndarray | None  # (M,3) in the geometry frame (meshes), for bounds
    faces: np.ndarray | None
    radius: float  # bounding radius about the geometry origin
    signature: tuple


_robot_parts: "weakref.WeakKeyDictionary[RobotModel, tuple[tuple[_Part, ...], pin.Data]]" = (
    weakref.WeakKeyDictionary())


def _parts_of(robot: RobotModel) -> tuple[tuple[_Part, ...], pin.Data]:
    hit = _robot_parts.get(robot)
    if hit is not None:
        return hit
    parts = []
    for go in robot.collision_model.geometryObjects:
        g = go.geometry
        verts = faces = None
        if isinstance(g, coal.BVHModelBase):
            verts = np.array(g.vertices(), dtype=float)
            faces = np.array([[t[0], t[1], t[2]] for t in
                              (g.tri_indices(i) for i in range(g.num_tris))], dtype=np.int32)
            if len(verts) < 4 or len(faces) < 1:
                log.warning("robot %s: mesh %s has no triangles; not drawn", robot.name, go.name)
                continue
            kind, size = "mesh", ()
            radius = float(np.linalg.norm(verts, axis=1).max())
            sig = ("mesh", str(go.meshPath), tuple(np.round(go.meshScale, 9)), len(verts),
                   len(faces), float(np.round(verts.sum(), 9)))
        elif isinstance(g, coal.Box):
            kind, size = "box", tuple(float(v) for v in g.halfSide)
            radius = float(np.linalg.norm(size))
            sig = (kind, size)
        elif isinstance(g, coal.Sphere):
            kind, size = "sphere", (float(g.radius),)
            radius = size[0]
            sig = (kind, size)
        elif isinstance(g, (coal.Capsule, coal.Cylinder)):
            kind = "capsule" if isinstance(g, coal.Capsule) else "cylinder"
            size = (float(g.radius), float(g.halfLength))
            radius = float(np.hypot(*size)) if kind == "cylinder" else size[0] + size[1]
            sig = (kind, size)
        else:
            log.warning("robot %s: geometry %s of type %s is not drawn", robot.name, go.name,
                        type(g).__name__)
            continue
        M = pin.SE3(go.placement)
        parts.append(_Part(go.name, kind, size, int(go.parentJoint), M, verts, faces, radius,
                           sig + (tuple(np.round(M.homogeneous.ravel(), 12)), int(go.parentJoint))))
    out = (tuple(parts), robot.model.createData())
    _robot_parts[robot] = out
    return out


def _robot_world_poses(robot: RobotModel, q: np.ndarray) -> list[np.ndarray]:
    """World 4×4 pose of every drawn geometry of ``robot`` at ``q`` (a private pinocchio Data)."""
    parts, data = _parts_of(robot)
    pin.forwardKinematics(robot.model, data, robot.pinocchio_q(q))
    return [(data.oMi[p.joint] * p.placement).homogeneous for p in parts]


# ---------------------------------------------------------------------------------------------
# scene bounds and default camera

def _bounds(snapshots: Sequence[SceneSnapshot]) -> tuple[np.ndarray, np.ndarray]:
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for snap in snapshots:
        for b in snap.bodies:
            blo, bhi = aabb(b.shape, b.pose)
            lo, hi = np.minimum(lo, blo), np.maximum(hi, bhi)
        for rs in snap.robots:
            parts, _ = _parts_of(rs.robot)
            for p, T in zip(parts, _robot_world_poses(rs.robot, rs.q)):
                if p.vertices is not None:
                    W = p.vertices @ T[:3, :3].T + T[:3, 3]
                    plo, phi = W.min(axis=0), W.max(axis=0)
                else:
                    plo, phi = T[:3, 3] - p.radius, T[:3, 3] + p.radius
                lo, hi = np.minimum(lo, plo), np.maximum(hi, phi)
    if not np.all(np.isfinite(lo)):
        lo, hi = np.array([-0.5, -0.5, 0.0]), np.array([0.5, 0.5, 0.5])
    return lo, hi


def default_camera(snapshots: SceneSnapshot | Sequence[SceneSnapshot], width: int = 640,
                   height: int = 480, *, azimuth: float = 150.0,
                   elevation: float = -25.0) -> Camera:
    """A camera, front-above (+x side, tilted down), that frames every body and robot link.

    The eight corners of the world bounding box of all given snapshots are fitted into the view
    (vertical field of view 45°, 8 % margin) for the given direction ``azimuth``/``elevation``.
    """
    snaps = _as_snapshots(snapshots)
    lo, hi = _bounds(snaps)
    centre = 0.5 * (lo + hi)
    az, el = np.radians(azimuth), np.radians(elevation)
    fwd = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.array([-np.sin(az), np.cos(az), 0.0])
    up = np.cross(right, fwd)
    tan_v = np.tan(np.radians(_FOVY_DEG) / 2.0)
    tan_h = tan_v * width / height
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])]) - centre
    depth = corners @ fwd
    need = np.maximum(np.abs(corners @ right) / tan_h, np.abs(corners @ up) / tan_v) - depth
    r = max(0.5 * float(np.linalg.norm(hi - lo)), 0.05)
    dist = max(1.08 * float(need.max()), 1.2 * r)  # stay outside the box
    return Camera(tuple(centre), float(dist), azimuth, elevation)


# ---------------------------------------------------------------------------------------------
# model building and caching

def _quat(R: np.ndarray) -> np.ndarray:
    mujoco = _mujoco()
    qt = np.empty(4)
    mujoco.mju_mat2Quat(qt, np.ascontiguousarray(R, dtype=float).ravel())
    return qt


class _Scene:
    """A compiled MuJoCo model of one scene structure, its data and per-size renderers."""

    def __init__(self, snap: SceneSnapshot) -> None:
        mujoco = _mujoco()
        spec = mujoco.MjSpec()
        spec.modelname = "ftamp_scene"
        vis = spec.visual
        vis.headlight.ambient = [0.35, 0.35, 0.35]
        vis.headlight.diffuse = [0.45, 0.45, 0.45]
        vis.headlight.specular = [0.1, 0.1, 0.1]
        vis.quality.shadowsize = 2048
        vis.map.znear = 0.005
        vis.map.zfar = 200.0
        vis.global_.fovy = _FOVY_DEG
        spec.stat.extent = 2.0
        spec.stat.center = [0.0, 0.0, 0.5]

        spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.80, 0.82, 0.84],
                         rgb2=[0.74, 0.76, 0.79], width=512, height=512)
        mat = spec.add_material(name="ground")
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
        mat.texrepeat = [2.0, 2.0]
        mat.texuniform = True
        mat.reflectance = 0.05
        wb = spec.worldbody
        wb.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0.0, 0.0, 0.05],
                    material="ground", rgba=[1, 1, 1, 1])
        wb.add_light(name="key", pos=[1.5, -1.0, 4.0], dir=[-0.3, 0.2, -1.0], castshadow=True,
                     diffuse=[0.55, 0.55, 0.55], specular=[0.2, 0.2, 0.2],
                     type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
        wb.add_light(name="fill", pos=[-2.0, 2.0, 3.0], dir=[0.5, -0.5, -0.7], castshadow=False,
                     diffuse=[0.25, 0.25, 0.25], specular=[0.0, 0.0, 0.0],
                     type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)

        meshes: dict[tuple, str] = {}
        self.n_robot_parts: list[int] = []
        k = 0
        for ri, rs in enumerate(snap.robots):
            parts, _ = _parts_of(rs.robot)
            self.n_robot_parts.append(len(parts))
            for p in parts:
                body = wb.add_body(name=f"r{ri}_{k}", mocap=True)
                g = dict(name=f"r{ri}_{p.name}_{k}", rgba=list(rs.rgba), contype=0,
                         conaffinity=0, group=1)
                if p.kind == "mesh":
                    mname = meshes.get(p.signature)
                    if mname is None:
                        mname = f"mesh{len(meshes)}"
                        m = spec.add_mesh(name=mname)
                        m.uservert = p.vertices.ravel().tolist()
                        m.userface = p.faces.ravel().tolist()
                        # shell inertia: robust for open meshes. MuJoCo re-centres the
                        # mesh and offsets the geom frame: it is drawn where it was given.
                        m.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
                        meshes[p.signature] = mname
                    body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mname, **g)
                else:
                    gtype = {"box": mujoco.mjtGeom.mjGEOM_BOX,
                             "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
                             "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
                             "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER}[p.kind]
                    size = list(p.size) + [0.0] * (3 - len(p.size))
                    body.add_geom(type=gtype, size=size, **g)
                k += 1
        for bi, b in enumerate(snap.bodies):
            body = wb.add_body(name=f"b{bi}", mocap=True)
            s = b.shape
            if isinstance(s, Box):
                gtype, size = mujoco.mjtGeom.mjGEOM_BOX, [0.5 * v for v in s.size]
            elif isinstance(s, Sphere):
                gtype, size = mujoco.mjtGeom.mjGEOM_SPHERE, [s.radius, 0.0, 0.0]
            elif isinstance(s, Capsule):
                gtype, size = mujoco.mjtGeom.mjGEOM_CAPSULE, [s.radius, 0.5 * s.length, 0.0]
            else:
                assert isinstance(s, Cylinder)
                gtype, size = mujoco.mjtGeom.mjGEOM_CYLINDER, [s.radius, 0.5 * s.length, 0.0]
            body.add_geom(name=f"body_{bi}", type=gtype, size=size, rgba=list(b.rgba),
                          contype=0, conaffinity=0, group=1)
        try:
            self.model = spec.compile()
        except Exception as exc:  # mujoco raises ValueError with the compiler message
            raise InputError(f"cannot build the MuJoCo scene: {exc}", source="render",
                             field="snapshot", value=snap.label) from exc
        self.model.opt.gravity[:] = 0.0
        self.data = mujoco.MjData(self.model)
        self.renderers: dict[tuple[int, int], object] = {}

    def set_poses(self, snap: SceneSnapshot) -> None:
        mujoco = _mujoco()
        k = 0
        for rs in snap.robots:
            for T in _robot_world_poses(rs.robot, rs.q):
                self.data.mocap_pos[k] = T[:3, 3]
                self.data.mocap_quat[k] = _quat(T[:3, :3])
                k += 1
        for b in snap.bodies:
            self.data.mocap_pos[k] = b.pose[:3, 3]
            self.data.mocap_quat[k] = _quat(b.pose[:3, :3])
            k += 1
        mujoco.mj_kinematics(self.model, self.data)

    def renderer(self, width: int, height: int):
        r = self.renderers.get((width, height))
        if r is None:
            mujoco = _mujoco()
            g = self.model.vis.global_
            g.offwidth = max(int(g.offwidth), width)
            g.offheight = max(int(g.offheight), height)
            try:
                r = mujoco.Renderer(self.model, height=height, width=width)
            except Exception as exc:
                raise OffscreenGLError(f"cannot create a {width}x{height} offscreen renderer "
                                       f"with MUJOCO_GL={backend()}: {exc}") from exc
            self.renderers[(width, height)] = r
        return r

    def close(self) -> None:
        for r in self.renderers.values():
            r.close()
        self.renderers.clear()


_scenes: "OrderedDict[tuple, _Scene]" = OrderedDict()
_stats = {"models_built": 0, "frames": 0}
_atexit_registered: list[bool] = []


def _structure_key(snap: SceneSnapshot) -> tuple:
    robots = tuple((tuple(p.signature for p in _parts_of(rs.robot)[0]), rs.rgba)
                   for rs in snap.robots)
    bodies = tuple((type(b.shape).__name__, b.shape, b.rgba) for b in snap.bodies)
    return robots, bodies


def _scene_for(snap: SceneSnapshot) -> _Scene:
    key = _structure_key(snap)
    scene = _scenes.get(key)
    if scene is not None:
        _scenes.move_to_end(key)
        return scene
    t0 = time.perf_counter()
    scene = _Scene(snap)
    _stats["models_built"] += 1
    log.debug("built MuJoCo scene model in %.3f s (%d geoms)", time.perf_counter() - t0,
              scene.model.ngeom)
    _scenes[key] = scene
    if not _atexit_registered:
        # close GL contexts while the interpreter is intact (not in __del__ at shutdown)
        atexit.register(clear_render_cache)
        _atexit_registered.append(True)
    while len(_scenes) > _MAX_SCENES:
        _, old = _scenes.popitem(last=False)
        old.close()
    return scene


def clear_render_cache() -> None:
    """Close every cached renderer (GL context) and forget the compiled scene models."""
    while _scenes:
        _, s = _scenes.popitem()
        s.close()


def render_stats() -> dict[str, int]:
    """Counters since import: ``models_built`` (scene compilations), ``frames`` rendered,
    ``cached_scenes`` alive."""
    return dict(_stats, cached_scenes=len(_scenes))


# ---------------------------------------------------------------------------------------------
# public rendering API

def _as_snapshots(snapshots) -> list[SceneSnapshot]:
    snaps = [snapshots] if isinstance(snapshots, SceneSnapshot) else list(snapshots)
    for i, s in enumerate(snaps):
        if not isinstance(s, SceneSnapshot):
            raise InvalidValueError("expected SceneSnapshot objects", field=f"snapshots.{i}",
                                    value=type(s).__name__)
    return snaps


def _check_size(width: int, height: int) -> tuple[int, int]:
    for name, v in (("width", width), ("height", height)):
        if int(v) != v or not _MIN_SIZE <= int(v) <= _MAX_SIZE:
            raise InvalidValueError(f"image {name} must be an integer in [{_MIN_SIZE}, "
                                    f"{_MAX_SIZE}]", field=name, value=v)
    return int(width), int(height)


def render_arrays(snapshots: SceneSnapshot | Sequence[SceneSnapshot], width: int = 640,
                  height: int = 480, camera: Camera | None = None) -> list[np.ndarray]:
    """Render snapshots to ``(height, width, 3)`` uint8 RGB arrays (one per snapshot).

    ``camera=None`` uses :func:`default_camera` of all the snapshots together.
    """
    snaps = _as_snapshots(snapshots)
    width, height = _check_size(width, height)
    if camera is not None and not isinstance(camera, Camera):
        raise InvalidValueError("camera must be a Camera or None", field="camera",
                                value=type(camera).__name__)
    if not snaps:
        return []
    mujoco = _mujoco()
    cam = camera if camera is not None else default_camera(snaps, width, height)
    mcam = mujoco.MjvCamera()
    mcam.type = mujoco.mjtCamera.mjCAMERA_FREE
    mcam.lookat[:] = cam.lookat
    mcam.distance = cam.distance
    mcam.azimuth = cam.azimuth
    mcam.elevation = cam.elevation
    out = []
    for snap in snaps:
        t0 = time.perf_counter()
        scene = _scene_for(snap)
        scene.set_poses(snap)
        r = scene.renderer(width, height)
        r.update_scene(scene.data, camera=mcam)
        out.append(np.array(r.render(), dtype=np.uint8))
        _stats["frames"] += 1
        log.debug("rendered %r in %.3f s", snap.label, time.perf_counter() - t0)
    return out


def _draw_label(img: np.ndarray, label: str):
    from PIL import Image, ImageDraw, ImageFont

    im = Image.fromarray(img)
    if label:
        draw = ImageDraw.Draw(im)
        try:
            font = ImageFont.load_default(size=max(12, img.shape[0] // 30))
        except TypeError:  # Pillow without FreeType sizing
            font = ImageFont.load_default()
        x0, y0, x1, y1 = draw.textbbox((8, 6), label, font=font)
        draw.rectangle((x0 - 4, y0 - 3, x1 + 4, y1 + 3), fill=(255, 255, 255))
        draw.text((8, 6), label, fill=(20, 20, 20), font=font)
    return im


def render_png(snapshots: SceneSnapshot | Sequence[SceneSnapshot],
               paths: str | os.PathLike | Sequence[str | os.PathLike], width: int = 640,
               height: int = 480, camera: Camera | None = None, *,
               draw_label: bool = True) -> list[Path]:
    """Render snapshots offscreen and write one PNG per snapshot; return the written paths.

    ``paths``: one path per snapshot (a single path for a single snapshot). Parent folders are
    created. ``draw_label`` writes each snapshot's ``label`` in the top-left corner.
    Keyframes of one scene structure reuse one compiled model (only poses change).
    """
    snaps = _as_snapshots(snapshots)
    if isinstance(paths, (str, os.PathLike)):
        plist = [Path(paths)]
    else:
        plist = [Path(p) for p in paths]
    if len(plist) != len(snaps):
        raise InputError(f"{len(snaps)} snapshots but {len(plist)} paths", field="paths",
                         value=[str(p) for p in plist])
    for p in plist:
        if p.suffix.lower() != ".png":
            raise InputError("output path must end in .png", field="paths", value=str(p))
    images = render_arrays(snaps, width, height, camera)
    out = []
    for snap, img, p in zip(snaps, images, plist):
        p.parent.mkdir(parents=True, exist_ok=True)
        im = _draw_label(img, snap.label if draw_label else "")
        im.save(p, format="PNG")
        out.append(p)
    return out
