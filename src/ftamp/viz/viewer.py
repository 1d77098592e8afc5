"""A browser viewer of a solution: ONE self-contained HTML file (no network when viewing).

What the page shows
-------------------
* the scene in 3D — every robot with its geometry (the URDF collision meshes pinocchio loaded:
  the Panda's convex-hull links and finger boxes, the same geometry the PNG renderer draws),
  the surfaces, obstacles and movable objects — in the `meshcat <https://github.com/meshcat-dev>`_
  viewer (three.js, orbit camera, scene tree);
* the motion: every keyframe of the solution and, when the solution has them, the waypoints of
  every phase (held objects move with the gripper); play/pause, a scrubber and the time;
* the task plan beside it, the current step highlighted (``s0`` the initial state, step ``k``
  the action that ends at keyframe ``k``).

How it is made (and why it is self-contained)
---------------------------------------------
The page is meshcat's own *static HTML export* format (what ``meshcat.Visualizer.static_html``
returns), produced offline, without starting meshcat's ZMQ/websocket server: the meshcat
JavaScript bundle shipped inside the ``meshcat`` Python package
(``meshcat/viewer/dist/main.min.js``, three.js included) is inlined into a ``<script>`` tag and
the scene is a list of meshcat commands (``set_object`` with triangle meshes, ``set_property``
for the camera), msgpack-encoded with meshcat's own ``commands``/``geometry`` classes and
embedded base64. The animation is driven by a small script of this module: the world transform
of every moving node at every frame is embedded as JSON and applied with meshcat's
``viewer.handle_command({type: "set_transform", ...})`` when the scrubber moves or the clock
ticks. Nothing is fetched: no CDN, no fonts, no ``fetch()``.

URL hash: ``#t=1.5`` shows time 1.5 (keyframe units: keyframe ``k`` is at ``t = k``),
``#frame=7`` the 8th frame, ``#play`` starts playing. ``window.ftampViewer`` exposes
``setFrame(i)``, ``setTime(t)``, ``frame()``, ``frames`` and ``plan`` (for tests and scripts).

Determinism: the same solution gives byte-identical HTML (meshcat's random UUIDs are replaced
by counters).
"""

from __future__ import annotations

import base64
import html
import json
import logging
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ftamp.errors import InputError
from ftamp.geometry.shapes import Box, Capsule, Cylinder, Sphere
from ftamp.solution import Solution, pose7_to_matrix
from ftamp.viz.snapshot import BodyState, RobotState, SceneSnapshot

__all__ = ["Frame", "solution_frames", "write_viewer", "viewer_html", "as_domain"]

log = logging.getLogger(__name__)

#: the colour robots are drawn in (a light Panda grey, like the PNG renderer)
ROBOT_RGBA = (0.85, 0.85, 0.88, 1.0)


@dataclass(frozen=True)
class Frame:
    """One instant of a solution's motion: ``t`` in keyframe units (keyframe ``k`` at ``t=k``),
    ``step`` the plan step it belongs to (0: initial state, ``k``: the phase/action that ends at
    keyframe ``k``), ``keyframe`` the keyframe index or None for a waypoint."""

    t: float
    step: int
    keyframe: int | None
    snapshot: SceneSnapshot


def as_domain(domain_or_problem):
    """A :class:`~ftamp.pntc.Domain` from a Domain or a :class:`~ftamp.scene.Problem`."""
    from ftamp.pntc.domain import Domain
    from ftamp.scene.problem import Problem

    if isinstance(domain_or_problem, Domain):
        return domain_or_problem
    if isinstance(domain_or_problem, Problem):
        from ftamp.pntc.from_problem import domain_from_problem

        return domain_from_problem(domain_or_problem)
    raise InputError("expected a Problem or a Domain", field="problem",
                     value=type(domain_or_problem).__name__)


def _gripper(ent, q, model=None) -> np.ndarray:
    """World pose of the gripper at q; ``model``: the robot as it stands (a two-ended robot
    after a climb: rooted at its standing end, its free end the gripper)."""
    model = ent.model if model is None else model
    frame = model.gripper_frame
    if frame is None:
        raise InputError("robot has no gripper frame; cannot move held objects",
                         field=f"robots.{ent.name}.gripper_frame", value=None)
    return np.asarray(model.frame_pose(np.asarray(q, dtype=float), frame).homogeneous)


def _standing_models(w, sol: Solution) -> list[dict]:
    """Per keyframe, the model each robot is drawn with: its own, or for a two-ended robot
    after a climb the chain rooted at its standing end placed where it stands
    (:func:`ftamp.validate.stances`)."""
    K = len(sol.keyframes)
    models = [{r: e.model for r, e in w.robots.items()} for _ in range(K)]
    if not any(e.two_ended is not None for e in w.robots.values()) or len(sol.states) < K:
        return models
    from ftamp.validate import stances

    Q = [{r: np.asarray(kf["robots"][r], dtype=float) for r in w.robots} for kf in sol.keyframes]
    P = [{x: pose7_to_matrix(kf["objects"][x]) for x in w.objects} for kf in sol.keyframes]
    cache: dict = {}
    for k, st in enumerate(stances(w, sol.states, Q, P)):
        for r, (end, _, W) in st.items():
            if W is not None:
                key = (r, end, np.round(W, 12).tobytes())
                if key not in cache:
                    cache[key] = w.robots[r].two_ended.anchored_at(end, W)
                models[k][r] = cache[key]
    return models


def _check(domain, sol: Solution) -> None:
    w = domain.world
    for k, kf in enumerate(sol.keyframes):
        for r in w.robots:
            if r not in kf.get("robots", {}):
                raise InputError("keyframe lacks a robot of the problem",
                                 source=sol.problem_file or sol.problem,
                                 field=f"keyframes[{k}].robots", value=r)
            if len(kf["robots"][r]) != w.robots[r].nq:
                raise InputError(f"robot configuration needs {w.robots[r].nq} values",
                                 source=sol.problem_file or sol.problem,
                                 field=f"keyframes[{k}].robots.{r}", value=len(kf["robots"][r]))
        for x in w.objects:
            if x not in kf.get("objects", {}):
                raise InputError("keyframe lacks an object of the problem",
                                 source=sol.problem_file or sol.problem,
                                 field=f"keyframes[{k}].objects", value=x)
    if sol.states and sol.keyframes and len(sol.states) != len(sol.keyframes):
        raise InputError("states and keyframes differ in number", field="states",
                         value=(len(sol.states), len(sol.keyframes)))


def _static_bodies(w) -> list[BodyState]:
    out = [BodyState(n, s.shape, s.pose, s.rgba) for n, s in w.surfaces.items()]
    out += [BodyState(n, o.shape, o.pose, o.rgba) for n, o in w.obstacles.items()]
    return out


def _object_body(obj, T: np.ndarray) -> BodyState:
    if obj.shape_offset is not None:
        T = T @ np.asarray(obj.shape_offset)
    return BodyState(obj.name, obj.shape, T, obj.rgba)


def _label(sol: Solution, step: int, kf: int | None) -> str:
    if step == 0:
        return "s0: initial state"
    action = sol.plan[step - 1] if step - 1 < len(sol.plan) else f"step {step}"
    return f"{step}: {action}" + ("" if kf is not None else " (moving)")


def solution_frames(domain_or_problem, solution: Solution, *, trajectory: bool = True,
                    interpolate: int = 0) -> list[Frame]:
    """The frames of a solution's motion, in time order.

    Keyframes come from the solution's robot configurations and object *world* poses. Between
    keyframes ``k-1`` and ``k`` (phase ``k``) come the interior waypoints of the solution's
    trajectories when ``trajectory`` is true and the solution has them; otherwise, when
    ``interpolate > 0``, that many joint-space linear interpolations (a drawing aid, not a
    checked motion). An object whose parent in state ``k-1`` is a robot moves with that robot's
    gripper: its pose relative to the gripper is taken at keyframe ``k-1`` (the pick keyframe or
    a later one while it is held) from the solution's world poses and forward kinematics.
    """
    domain = as_domain(domain_or_problem)
    w = domain.world
    sol = solution
    _check(domain, sol)
    if not sol.keyframes:
        return []
    static = _static_bodies(w)
    K = len(sol.keyframes) - 1
    standing = _standing_models(w, sol)

    def snap(qs: dict, poses: dict, label: str, k: int) -> SceneSnapshot:
        robots = tuple(RobotState(standing[k][r], qs[r], ROBOT_RGBA) for r in w.robots)
        bodies = tuple(static) + tuple(_object_body(w.objects[x], poses[x]) for x in w.objects)
        return SceneSnapshot(robots, bodies, label)

    def keyframe(k: int) -> tuple[dict, dict]:
        qs = {r: np.asarray(sol.keyframes[k]["robots"][r], dtype=float) for r in w.robots}
        poses = {x: pose7_to_matrix(sol.keyframes[k]["objects"][x]) for x in w.objects}
        return qs, poses

    have_traj = trajectory and len(sol.trajectories) == K and K > 0
    frames = [Frame(0.0, 0, 0, snap(*keyframe(0), _label(sol, 0, 0), 0))]
    for k in range(1, K + 1):
        q0, X0 = keyframe(k - 1)
        q1, _ = keyframe(k)
        # objects held during phase k: parent in state k-1 is a robot
        held: dict[str, tuple[str, np.ndarray]] = {}
        if sol.states and k - 1 < len(sol.states):
            for x in w.objects:
                p = sol.states[k - 1].get(f"parent_{x}")
                if p in w.robots:
                    rel = np.linalg.solve(_gripper(w.robots[p], q0[p], standing[k - 1][p]), X0[x])
                    held[x] = (p, rel)
        inner: list[dict] = []
        if have_traj:
            tr = sol.trajectories[k - 1]
            n = min(len(tr[r]) for r in w.robots) if w.robots else 0
            for i in range(1, n - 1):
                inner.append({r: np.asarray(tr[r][i], dtype=float) for r in w.robots})
            denom = max(n - 1, 1)
            times = [(k - 1) + i / denom for i in range(1, n - 1)]
        elif interpolate > 0:
            for i in range(1, interpolate + 1):
                s = i / (interpolate + 1)
                inner.append({r: (1 - s) * q0[r] + s * q1[r] for r in w.robots})
            times = [(k - 1) + i / (interpolate + 1) for i in range(1, interpolate + 1)]
        else:
            times = []
        for t, qs in zip(times, inner):
            poses = dict(X0)
            for x, (r, rel) in held.items():
                poses[x] = _gripper(w.robots[r], qs[r], standing[k - 1][r]) @ rel
            frames.append(Frame(float(t), k, None, snap(qs, poses, _label(sol, k, None), k - 1)))
        frames.append(Frame(float(k), k, k, snap(*keyframe(k), _label(sol, k, k), k)))
    return frames


# ---------------------------------------------------------------------------------------------
# meshcat scene

def _prim_mesh(kind: str, size: Sequence[float], n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh (vertices, faces) of a z-axis cylinder (radius, half length) or capsule
    (radius, half length of the segment), centred at the origin."""
    r, h = float(size[0]), float(size[1])
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    ring = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    if kind == "cylinder":
        rings = [(-h, r), (h, r)]
    else:  # capsule: a pole, latitude rings of the lower and upper hemisphere, a pole
        m = max(3, n // 4)
        a = [j * np.pi / (2 * m) for j in range(1, m + 1)]
        rings = ([(-h - r, 0.0)] + [(-h - r * np.cos(t), r * np.sin(t)) for t in a]
                 + [(h + r * np.cos(t), r * np.sin(t)) for t in a[::-1]] + [(h + r, 0.0)])
    verts, faces = [], []
    idx = []
    for z, rr in rings:
        if rr == 0.0:
            idx.append([len(verts)])
            verts.append([0.0, 0.0, z])
        else:
            idx.append(list(range(len(verts), len(verts) + n)))
            verts.extend([[rr * c, rr * s, z] for c, s in ring])
    if kind == "cylinder":
        for z, ids in ((-h, idx[0]), (h, idx[1])):
            c = len(verts)
            verts.append([0.0, 0.0, z])
            for i in range(n):
                a, b = ids[i], ids[(i + 1) % n]
                faces.append([c, b, a] if z < 0 else [c, a, b])
    for lo, hi in zip(idx[:-1], idx[1:]):
        if len(lo) == 1:
            faces.extend([[lo[0], hi[(i + 1) % n], hi[i]] for i in range(n)])
        elif len(hi) == 1:
            faces.extend([[lo[i], lo[(i + 1) % n], hi[0]] for i in range(n)])
        else:
            for i in range(n):
                j = (i + 1) % n
                faces.append([lo[i], lo[j], hi[j]])
                faces.append([lo[i], hi[j], hi[i]])
    return np.asarray(verts, dtype=float), np.asarray(faces, dtype=np.int64)


class _Ids:
    def __init__(self) -> None:
        self.n = 0

    def __call__(self, el):
        self.n += 1
        el.uuid = f"ftamp-{self.n:05d}"
        return el


def _rgb_int(rgba) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def _node_object(kind: str, size, vertices, faces, rgba, ids: _Ids):
    _meshcat()
    import meshcat.geometry as mg

    if kind == "box":
        geom = mg.Box([2 * float(s) for s in size])            # half sides -> lengths
    elif kind == "sphere":
        geom = mg.Sphere(float(size[0]))
    elif kind in ("cylinder", "capsule"):
        v, f = _prim_mesh(kind, size)
        geom = mg.TriangularMeshGeometry(v, f)
    else:
        geom = mg.TriangularMeshGeometry(vertices, faces)
    ids(geom)
    opacity = float(rgba[3]) if len(rgba) > 3 else 1.0
    mat = ids(mg.MeshLambertMaterial(color=_rgb_int(rgba), opacity=opacity,
                                     transparent=opacity < 1.0))
    return ids(mg.Mesh(geom, mat))


def _body_part(b: BodyState) -> tuple[str, tuple, None, None]:
    s = b.shape
    if isinstance(s, Box):
        return "box", tuple(0.5 * float(v) for v in s.size), None, None
    if isinstance(s, Sphere):
        return "sphere", (float(s.radius),), None, None
    if isinstance(s, Capsule):
        return "capsule", (float(s.radius), 0.5 * float(s.length)), None, None
    assert isinstance(s, Cylinder)
    return "cylinder", (float(s.radius), 0.5 * float(s.length)), None, None


def _node_name(s: str) -> str:
    return "".join(c if c.isalnum() or c in "_-." else "_" for c in s)


def _meshcat():
    """meshcat's ``commands`` module (its package import pulls in the ZMQ server module, which
    warns about a pyzmq deprecation: silenced here)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat.commands as mc
    return mc


def _scene(frames: list[Frame]):
    """(meshcat command blobs, moving node paths, per-frame transforms)."""
    import umsgpack

    mc = _meshcat()

    from ftamp.viz import render as _render

    first = frames[0].snapshot
    ids = _Ids()
    blobs: list[bytes] = []
    paths: list[str] = []
    static_T: list[tuple[str, np.ndarray]] = []
    for rs in first.robots:
        parts, _ = _render._parts_of(rs.robot)
        for i, p in enumerate(parts):
            path = f"/ftamp/robots/{_node_name(rs.robot.name)}/{i:02d}_{_node_name(p.name)}"
            obj = _node_object(p.kind, p.size, p.vertices, p.faces, rs.rgba, ids)
            blobs.append(umsgpack.packb(mc.SetObject(obj, path=_MPath(path)).lower()))
            paths.append(path)
    moving_bodies = set()
    for f in frames[1:]:
        for b0, b1 in zip(first.bodies, f.snapshot.bodies):
            if not np.allclose(b0.pose, b1.pose, atol=1e-9):
                moving_bodies.add(b0.name)
    for b in first.bodies:
        path = f"/ftamp/bodies/{_node_name(b.name)}"
        kind, size, _, _ = _body_part(b)
        obj = _node_object(kind, size, None, None, b.rgba, ids)
        blobs.append(umsgpack.packb(mc.SetObject(obj, path=_MPath(path)).lower()))
        if b.name in moving_bodies:
            paths.append(path)
        else:
            static_T.append((path, b.pose))
    for path, T in static_T:
        blobs.append(umsgpack.packb(mc.SetTransform(np.asarray(T), _MPath(path)).lower()))

    def transforms(s: SceneSnapshot) -> list[np.ndarray]:
        out = []
        for rs in s.robots:
            out.extend(_render._robot_world_poses(rs.robot, rs.q))
        out.extend(b.pose for b in s.bodies if b.name in moving_bodies)
        return out

    per_frame = []
    for f in frames:
        Ts = transforms(f.snapshot)
        if len(Ts) != len(paths):
            raise InputError("frames of a solution differ in structure", field="frames",
                             value=f.snapshot.label)
        # column-major 4x4, as three.js Matrix4.fromArray expects
        per_frame.append([[round(float(v), 6) for v in np.asarray(T).T.ravel()] for T in Ts])

    cam = _render.default_camera([f.snapshot for f in frames], 960, 720)
    az, el = np.radians(cam.azimuth), np.radians(cam.elevation)
    fwd = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    # meshcat's camera has a 75 degree vertical field of view, the PNG renderer's 45
    dist = cam.distance * np.tan(np.radians(22.5)) / np.tan(np.radians(37.5))
    d = -dist * fwd                               # camera position relative to the look-at point
    Tc = np.eye(4)
    Tc[:3, 3] = cam.lookat
    blobs.append(umsgpack.packb(mc.SetTransform(Tc, _MPath("/Cameras/default")).lower()))
    # the camera sits in meshcat's y-up "rotated" frame: world (x, y, z) -> (x, z, -y)
    blobs.append(umsgpack.packb(mc.SetProperty("position", [float(d[0]), float(d[2]), float(-d[1])],
                                               _MPath("/Cameras/default/rotated/<object>")).lower()))
    # the scene has its own ground (the table); meshcat's grid at z = 0 only clutters it
    blobs.append(umsgpack.packb(mc.SetProperty("visible", False, _MPath("/Grid")).lower()))
    return blobs, paths, per_frame


class _MPath:
    """A meshcat path given as a string (meshcat.path.Path wants tuples)."""

    def __init__(self, s: str) -> None:
        self.s = s

    def lower(self) -> str:
        return self.s


def _bundle() -> str:
    _meshcat()
    import meshcat

    p = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    try:
        js = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"meshcat's JavaScript bundle is missing: {exc}", source=str(p)) from None
    return js.replace("</script", "<\\/script")


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
html, body {{ margin: 0; height: 100%; font: 14px/1.35 system-ui, sans-serif; }}
#app {{ display: flex; height: 100vh; }}
#scene {{ position: relative; flex: 1 1 auto; min-width: 0; }}
#meshcat-pane {{ width: 100%; height: 100vh; overflow: hidden; }}
#side {{ flex: 0 0 320px; display: flex; flex-direction: column; border-left: 1px solid #ccc;
        background: #fafafa; color: #222; }}
#side h1 {{ font-size: 16px; margin: 10px 12px 2px; }}
#meta {{ margin: 0 12px 8px; color: #555; font-size: 12px; }}
#plan {{ flex: 1 1 auto; overflow-y: auto; margin: 0; padding: 0 8px; list-style: none; }}
#plan li {{ padding: 5px 8px; margin: 2px 0; border-radius: 4px; cursor: pointer;
           font-family: ui-monospace, monospace; font-size: 13px; }}
#plan li.current {{ background: #ffb000; color: #000; font-weight: bold; }}
#controls {{ padding: 10px 12px; border-top: 1px solid #ccc; }}
#controls button {{ width: 80px; }}
#scrub {{ width: 100%; margin-top: 8px; }}
#time {{ font-family: ui-monospace, monospace; font-size: 12px; color: #444; }}
#note {{ margin: 6px 12px; color: #a33; font-size: 12px; }}
</style>
</head>
<body>
<div id="app">
  <div id="scene"><div id="meshcat-pane"></div></div>
  <div id="side">
    <h1>{heading}</h1>
    <div id="meta">{meta}</div>
    {note}
    <ol id="plan"></ol>
    <div id="controls">
      <button id="play" type="button">Play</button>
      <span id="time"></span>
      <input id="scrub" type="range" min="0" max="0" step="1" value="0">
    </div>
  </div>
</div>
<script>
{bundle}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  function b64(s) {{
    var bin = atob(s), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }}
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) viewer.handle_command_bytearray(b64(commands[i]));
}})();
</script>
<script>
(function () {{
  "use strict";
  var DATA = {data};
  var frames = DATA.frames, paths = DATA.paths, plan = DATA.plan;
  var scrub = document.getElementById("scrub"), playBtn = document.getElementById("play");
  var timeEl = document.getElementById("time"), planEl = document.getElementById("plan");
  var items = [];
  var labels = ["s0: initial state"].concat(plan.map(function (a, i) {{ return (i + 1) + ": " + a; }}));
  labels.forEach(function (text, i) {{
    var li = document.createElement("li");
    li.textContent = text;
    li.dataset.step = i;
    li.addEventListener("click", function () {{ pause(); setTime(i); }});
    planEl.appendChild(li);
    items.push(li);
  }});
  scrub.max = String(Math.max(frames.length - 1, 0));
  var current = -1, playing = false, clockT = 0, last = null;
  var tEnd = frames.length ? frames[frames.length - 1].t : 0;

  function setFrame(i) {{
    if (!frames.length) return;
    i = Math.max(0, Math.min(frames.length - 1, Math.round(i)));
    var f = frames[i];
    for (var k = 0; k < paths.length; k++)
      viewer.handle_command({{type: "set_transform", path: paths[k], matrix: f.T[k]}});
    current = i;
    clockT = f.t;
    scrub.value = String(i);
    timeEl.textContent = "t = " + f.t.toFixed(2) + " / " + tEnd.toFixed(2) +
      "  (frame " + (i + 1) + "/" + frames.length + ")";
    items.forEach(function (li, s) {{ li.classList.toggle("current", s === f.step); }});
    if (items[f.step] && items[f.step].scrollIntoView) items[f.step].scrollIntoView({{block: "nearest"}});
    document.body.dataset.frame = String(i);
    document.body.dataset.step = String(f.step);
  }}
  function frameAt(t) {{
    var best = 0;
    for (var i = 0; i < frames.length; i++) if (frames[i].t <= t + 1e-9) best = i;
    return best;
  }}
  function setTime(t) {{ setFrame(frameAt(t)); }}
  function tick(now) {{
    if (!playing) return;
    if (last !== null) clockT += (now - last) / 1000 * DATA.speed;
    last = now;
    if (clockT >= tEnd) {{ clockT = tEnd; setFrame(frames.length - 1); pause(); return; }}
    var i = frameAt(clockT);
    if (i !== current) {{ var keep = clockT; setFrame(i); clockT = keep; }}
    requestAnimationFrame(tick);
  }}
  function play() {{
    if (!frames.length) return;
    if (current >= frames.length - 1) setFrame(0);
    playing = true; last = null; playBtn.textContent = "Pause";
    requestAnimationFrame(tick);
  }}
  function pause() {{ playing = false; playBtn.textContent = "Play"; }}
  playBtn.addEventListener("click", function () {{ if (playing) pause(); else play(); }});
  scrub.addEventListener("input", function () {{ pause(); setFrame(Number(scrub.value)); }});
  function fromHash() {{
    var h = (location.hash || "").replace(/^#/, "");
    var m = /(?:^|&)t=([-0-9.eE]+)/.exec(h), n = /(?:^|&)frame=([0-9]+)/.exec(h);
    if (m) setTime(parseFloat(m[1]));
    else if (n) setFrame(parseInt(n[1], 10));
    else if (current < 0) setFrame(0);
    if (/(?:^|&)play(?:&|$)/.test(h)) play();
  }}
  window.addEventListener("hashchange", fromHash);
  window.ftampViewer = {{ setFrame: setFrame, setTime: setTime, play: play, pause: pause,
    frame: function () {{ return current; }}, frames: frames, plan: plan, viewer: viewer }};
  fromHash();
  document.body.dataset.ready = "1";
}})();
</script>
</body>
</html>
"""


def viewer_html(domain_or_problem, solution: Solution, *, title: str | None = None,
                speed: float = 0.8) -> str:
    """The viewer page as a string (see :func:`write_viewer`). ``speed``: keyframes per second
    when playing."""
    domain = as_domain(domain_or_problem)
    sol = solution
    has_traj = bool(sol.trajectories) and len(sol.trajectories) == max(len(sol.keyframes) - 1, 0)
    frames = solution_frames(domain, sol, trajectory=True, interpolate=0 if has_traj else 12)
    if not frames:
        # no motion (unsolved): show the initial scene
        w = domain.world
        kf = {"robots": {r: np.asarray(e.q_init).tolist() for r, e in w.robots.items()},
              "objects": {}}
        from ftamp.solution import matrix_to_pose7

        kf["objects"] = {x: matrix_to_pose7(o.init_pose) for x, o in w.objects.items()}
        tmp = Solution(sol.problem, sol.solver, sol.seed, sol.status, keyframes=[kf],
                       versions={})
        frames = solution_frames(domain, tmp)
    blobs, paths, per_frame = _scene(frames)
    data = {
        "paths": paths,
        "plan": list(sol.plan),
        "speed": float(speed),
        "frames": [{"t": f.t, "step": f.step, "keyframe": f.keyframe, "T": T}
                   for f, T in zip(frames, per_frame)],
    }
    note = ""
    if not sol.solved:
        note = f'<div id="note">not solved: {html.escape(sol.status)} {html.escape(sol.message)}</div>'
    elif not has_traj:
        note = ('<div id="note">no trajectories in this solution: between keyframes the motion '
                'is a joint-space interpolation (not collision-checked)</div>')
    meta = (f"solver {html.escape(sol.solver)} · seed {sol.seed} · {html.escape(sol.status)}"
            f" · {sol.time_s:.2f} s · {len(sol.plan)} actions")
    heading = html.escape(title or sol.problem or "solution")
    page = _PAGE.format(
        title=html.escape(f"ftamp: {title or sol.problem}"),
        heading=heading, meta=meta, note=note, bundle=_bundle(),
        commands=json.dumps([base64.b64encode(b).decode("ascii") for b in blobs]),
        data=json.dumps(data, separators=(",", ":")).replace("</", "<\\/"))
    return page


def write_viewer(domain_or_problem, solution: Solution, path: str | os.PathLike, *,
                 title: str | None = None) -> Path:
    """Write the viewer of ``solution`` to ``path`` (one self-contained HTML file) atomically;
    return the path. ``domain_or_problem``: the :class:`~ftamp.scene.Problem` or
    :class:`~ftamp.pntc.Domain` the solution was computed for."""
    path = Path(path)
    page = viewer_html(domain_or_problem, solution, title=title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".viewer-", suffix=".html")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(page)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    log.info("wrote viewer %s (%d bytes)", path, len(page))
    return path
