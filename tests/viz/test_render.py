"""Offscreen rendering of scene snapshots (MuJoCo, EGL or OSMesa)."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp.errors import InputError, InvalidValueError
from ftamp.geometry.shapes import Box, Capsule, Cylinder, Sphere
from ftamp.robots import PANDA_HOME, panda
from ftamp.viz import (
    BodyState, Camera, OffscreenGLError, RobotState, SceneSnapshot, backend, clear_render_cache,
    default_camera, render_arrays, render_png, render_stats,
)
from ftamp.viz import render as render_mod

W, H = 320, 240
MAGENTA = (0.9, 0.1, 0.9, 1.0)  # robot colour: no other object of the scene is near it
TABLE_RGBA = (0.55, 0.38, 0.22, 1.0)
BLOCK_RGBA = (0.1, 0.3, 0.9, 1.0)


def _tr(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


@pytest.fixture(scope="module")
def gl():
    try:
        name = backend()
        render_arrays(SceneSnapshot(), 16, 16)  # a GL context can really be made
        return name
    except OffscreenGLError as exc:
        pytest.skip(f"no offscreen OpenGL backend (EGL/OSMesa) works here: {exc}")


@pytest.fixture(scope="module")
def robot():
    return panda(base_pose=_tr(0.0, 0.0, 0.4))


@pytest.fixture(scope="module")
def bodies():
    return (BodyState("table", Box((1.2, 0.9, 0.4)), _tr(0.3, 0.0, 0.2), TABLE_RGBA),
            BodyState("block", Box((0.06, 0.06, 0.06)), _tr(0.55, 0.15, 0.43), BLOCK_RGBA))


def _snap(robot, bodies, q, label="", rgba=MAGENTA):
    return SceneSnapshot((RobotState(robot, q, rgba),), bodies, label)


def _robot_pixels(img: np.ndarray) -> int:
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return int(np.sum((r > 90) & (b > 90) & (g < 0.5 * np.minimum(r, b))))


def _block_pixels(img: np.ndarray) -> int:
    r, g, b = (img[..., k].astype(int) for k in range(3))
    return int(np.sum((b > 100) & (b > r + 60) & (b > g + 40)))


def _read_png(path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        assert im.format == "PNG"
        return np.asarray(im.convert("RGB"))


def test_png_of_panda_on_table_with_block(gl, robot, bodies, tmp_path):
    out = render_png(_snap(robot, bodies, PANDA_HOME, "home"), tmp_path / "sub" / "home.png",
                     width=W, height=H)
    assert out == [tmp_path / "sub" / "home.png"] and out[0].is_file()
    img = _read_png(out[0])
    assert img.shape == (H, W, 3)
    assert img.std() > 8.0  # a blank (one-colour) image has 0
    assert _robot_pixels(img) > 500, "the robot is not visible"
    assert _block_pixels(img) > 20, "the block is not visible"
    # the colour test is specific to the robot: without it no such pixel is left
    (empty,) = render_arrays(SceneSnapshot((), bodies, "no robot"), W, H,
                             default_camera(_snap(robot, bodies, PANDA_HOME), W, H))
    assert _robot_pixels(empty) == 0
    assert _block_pixels(empty) > 20


def test_different_configurations_give_different_images(gl, robot, bodies, tmp_path):
    q2 = PANDA_HOME.copy()
    q2[0], q2[1], q2[3] = 1.0, 0.4, -1.6
    snaps = [_snap(robot, bodies, PANDA_HOME, "a"), _snap(robot, bodies, q2, "b")]
    paths = render_png(snaps, [tmp_path / "a.png", tmp_path / "b.png"], width=W, height=H)
    a, b = (_read_png(p).astype(int) for p in paths)
    differs = np.abs(a - b).max(axis=2) > 30
    assert differs.mean() > 0.01
    assert _robot_pixels(a.astype(np.uint8)) > 500 and _robot_pixels(b.astype(np.uint8)) > 500


def test_keyframes_of_one_scene_compile_one_model(gl, robot, bodies):
    clear_render_cache()
    before = render_stats()["models_built"]
    rng = np.random.default_rng(0)
    snaps = [_snap(robot, bodies, robot.random_configuration(rng), f"k{i}") for i in range(5)]
    imgs = render_arrays(snaps, 64, 48)
    assert len(imgs) == 5 and all(im.shape == (48, 64, 3) for im in imgs)
    assert render_stats()["models_built"] == before + 1
    # a second pass and a new size reuse it; another body set builds a second one
    render_arrays(snaps[:2], 80, 60)
    assert render_stats()["models_built"] == before + 1
    extra = bodies + (BodyState("ball", Sphere(0.03), _tr(0.4, -0.2, 0.43)),)
    render_arrays(_snap(robot, extra, PANDA_HOME), 64, 48)
    assert render_stats()["models_built"] == before + 2


def test_robot_meshes_sit_at_the_pinocchio_poses(gl, robot, bodies):
    q = robot.random_configuration(np.random.default_rng(3))
    snap = _snap(robot, bodies, q)
    scene = render_mod._scene_for(snap)
    scene.set_poses(snap)
    m, d = scene.model, scene.data
    parts, _ = render_mod._parts_of(robot)
    poses = render_mod._robot_world_poses(robot, q)
    checked = 0
    for k, (p, T) in enumerate(zip(parts, poses)):
        g = k + 1  # geom 0 is the ground
        if p.kind == "mesh":
            mid = m.geom_dataid[g]
            V = m.mesh_vert[m.mesh_vertadr[mid]:m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
            got = V @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]
            want = p.vertices @ T[:3, :3].T + T[:3, 3]
            assert np.allclose(np.sort(got, axis=0), np.sort(want, axis=0), atol=1e-6)
            checked += 1
        else:
            assert np.allclose(d.geom_xpos[g], T[:3, 3], atol=1e-9)
    assert checked == 9  # link0..link7 + hand
    # the hand's world pose matches the robot's own forward kinematics
    hand = [k for k, p in enumerate(parts) if p.name.startswith("panda_hand")][0]
    M = robot.fk(q).frame_matrix("panda_hand")
    local = robot.model.frames[robot.frame_id("panda_hand")].placement.inverse() * \
        parts[hand].placement  # geometry placement w.r.t. the hand frame (given w.r.t. joint)
    assert np.allclose(poses[hand], M @ local.homogeneous, atol=1e-9)


def test_all_shapes_and_explicit_camera(gl, robot):
    bodies = (BodyState("box", Box((0.2, 0.1, 0.05)), _tr(0.5, 0.0, 0.1), (1, 0, 0, 1)),
              BodyState("sphere", Sphere(0.05), _tr(0.5, 0.3, 0.1), (0, 1, 0, 1)),
              BodyState("capsule", Capsule(0.1, 0.03), _tr(0.5, -0.3, 0.1), (0, 0, 1, 1)),
              BodyState("cylinder", Cylinder(0.1, 0.04), _tr(0.2, 0.4, 0.1), (1, 1, 0, 1)))
    snap = SceneSnapshot((), bodies, "shapes")
    top = Camera((0.4, 0.0, 0.0), 2.0, azimuth=90.0, elevation=-89.0)
    a, b = render_arrays([snap, snap], W, H, top)
    assert np.array_equal(a, b)
    c, = render_arrays(snap, W, H)  # default camera: another view
    assert np.abs(a.astype(int) - c.astype(int)).max(axis=2).mean() > 5
    for img in (a, c):
        for ch in range(3):  # a saturated red, green and blue object each
            others = [k for k in range(3) if k != ch]
            mask = (img[..., ch] > 120) & np.all(img[..., others] < 0.4 * img[..., ch:ch + 1],
                                                  axis=-1)
            assert mask.sum() > 10


def test_misuse_raises_typed_errors(robot, bodies, tmp_path):
    with pytest.raises(InvalidValueError, match="7"):
        RobotState(robot, np.zeros(3))
    with pytest.raises(InvalidValueError, match="duplicate"):
        SceneSnapshot((), (bodies[0], bodies[0]))
    with pytest.raises(InvalidValueError, match=r"field 'bodies\.b\.pose', value \(3, 3\): cannot read pose"):
        BodyState("b", Box((0.1, 0.1, 0.1)), np.eye(3))
    with pytest.raises(InvalidValueError, match="colour"):
        BodyState("b", Box((0.1, 0.1, 0.1)), np.eye(4), (2.0, 0, 0))
    with pytest.raises(InvalidValueError, match="value -1.0: camera distance must be positive"):
        Camera((0, 0, 0), -1.0)
    snap = _snap(robot, bodies, PANDA_HOME)
    with pytest.raises(InputError, match="2 paths"):
        render_png(snap, [tmp_path / "a.png", tmp_path / "b.png"])
    with pytest.raises(InputError, match=".png"):
        render_png(snap, tmp_path / "a.jpg")
    with pytest.raises(InvalidValueError, match="width"):
        render_arrays(snap, width=0)


def test_snapshot_is_frozen_and_copies_q(robot, bodies):
    q = PANDA_HOME.copy()
    rs = RobotState(robot, q)
    q[0] = 1.0
    assert rs.q[0] == PANDA_HOME[0] and not rs.q.flags.writeable
    snap = SceneSnapshot([rs], list(bodies), "x")
    assert isinstance(snap.robots, tuple) and isinstance(snap.bodies, tuple)
    with pytest.raises(AttributeError, match="cannot assign to field 'label'"):
        snap.label = "y"  # type: ignore[misc]
    assert rs == RobotState(robot, PANDA_HOME) and rs != RobotState(robot, q)
    assert "table" in repr(snap)
