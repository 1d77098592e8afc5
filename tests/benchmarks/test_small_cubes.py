"""Small, low objects on a table at the height of a Panda's base: 4 cm cubes picked, placed on
a pad and stacked 0.3–0.6 m from the base, and a 6×6×5 cm box 0.49 m away, each solved with
``fnpp_trng`` and accepted by the (mesh-based) validator."""

import math

import numpy as np
import pytest

from ftamp import api
from ftamp.constraints.grasp import TopGrasp, top_grasp_depth
from ftamp.pntc.grasp import GraspModel


def _problem(tmp_path, d, angle_deg, size=(0.04, 0.04, 0.04), goal="pad", grasps=None):
    a = math.radians(angle_deg)
    x, y = d * math.cos(a), d * math.sin(a)
    pa = a - math.radians(60) if angle_deg >= 0 else a + math.radians(60)
    px, py = 0.45 * math.cos(pa), 0.45 * math.sin(pa)
    sx, sy, sz = size
    objects = (f"  - {{name: C, kind: block, size: [{sx}, {sy}, {sz}], init_parent: table, "
               f"init_pose: {{at: [{x:.4f}, {y:.4f}]}}}}\n")
    if goal == "stack":
        objects += ("  - {name: D, kind: block, size: [0.04, 0.04, 0.04], init_parent: pad, "
                    "init_pose: {at: [0, 0]}}\n")
    text = f"""format: ftamp-problem/1
name: small_{goal}
robots:
  - {{name: Q, kind: panda, base: {{xyz: [0, 0, 0.6]}}}}
surfaces:
  - {{name: table, size: [2.0, 2.0, 0.1], pose: {{xyz: [0, 0, 0.55]}}}}
  - {{name: pad, size: [0.1, 0.1, 0.02], pose: {{xyz: [{px:.4f}, {py:.4f}, 0.61]}}}}
objects:
{objects}goal:
  parents: {{C: {"D" if goal == "stack" else "pad"}}}
"""
    if grasps:
        text += f"settings: {{grasps: {{C: [{grasps}]}}}}\n"
    path = tmp_path / f"small_{goal}.yaml"
    path.write_text(text)
    return api.load(path)


CASES = [
    # distance, angle, size, goal, grasps, trajectory
    pytest.param(0.30, 0, (0.04,) * 3, "pad", None, True, id="cube_0.30_pad_traj"),
    pytest.param(0.45, 45, (0.04,) * 3, "stack", None, False, id="cube_0.45_stack"),
    pytest.param(0.60, 90, (0.04,) * 3, "pad", None, True, id="cube_0.60_pad_traj"),
    pytest.param(0.55, 0, (0.04,) * 3, "stack", "top", False, id="cube_0.55_top_stack"),
    pytest.param(0.49, 0, (0.06, 0.06, 0.05), "pad", None, True, id="box_6x6x5_0.49_pad_traj"),
]


@pytest.mark.parametrize("d, angle, size, goal, grasps, trajectory", CASES)
def test_small_objects_near_the_base(tmp_path, d, angle, size, goal, grasps, trajectory):
    problem = _problem(tmp_path, d, angle, size, goal, grasps)
    sol = api.solve(problem, solver="fnpp_trng", seed=0, time_limit=60, trajectory=trajectory)
    assert sol.status == "solved", sol.message
    report = api.validate(problem, sol)
    assert report.ok, report


def test_grasp_depth_fits_the_object_height():
    assert top_grasp_depth(0.09) == pytest.approx(0.02)      # the thesis blocks: as before
    assert top_grasp_depth(0.05) == pytest.approx(0.02)
    assert top_grasp_depth(0.04) == pytest.approx(0.015)     # 2.5 cm above the support
    assert top_grasp_depth(0.02) == pytest.approx(0.005)
    assert top_grasp_depth(0.005) == 0.0
    assert TopGrasp("b", [0.06, 0.15, 0.09]).depth == pytest.approx(0.02)
    assert TopGrasp("b", [0.04, 0.04, 0.04]).depth == pytest.approx(0.015)
    assert TopGrasp("b", [0.04, 0.04, 0.04], depth=0.02).depth == 0.02   # explicit wins


def test_two_finger_grasps_close_across_a_horizontal_axis(tmp_path):
    """A box lower than it is wide is gripped across x or y (closing along z would need a
    finger under it); the thesis' blocks keep their thinnest axis."""
    problem = _problem(tmp_path, 0.49, 0, size=(0.06, 0.06, 0.05))
    gm = GraspModel(api._domain(problem).world)
    assert gm.model("C") == ("two_finger", 0)
    problem = _problem(tmp_path, 0.49, 0, size=(0.07, 0.05, 0.03))
    assert GraspModel(api._domain(problem).world).model("C") == ("two_finger", 1)
    problem = _problem(tmp_path, 0.49, 0, size=(0.06, 0.15, 0.09))
    assert GraspModel(api._domain(problem).world).model("C") == ("two_finger", 0)
    # a plate too wide for the opening along x and y: along z, as before
    problem = _problem(tmp_path, 0.3, 0, size=(0.09, 0.09, 0.02))
    assert GraspModel(api._domain(problem).world).model("C") == ("two_finger", 2)
    assert np.isfinite(top_grasp_depth(0.02))
