"""The initial-state check (``api.check``, and the same check before every ``api.solve``):
clearances against the problem's own collision margin, robots at q_init, joint limits; every
built-in problem passes it (the guard against false alarms)."""

from __future__ import annotations

import copy
import re
import time
from pathlib import Path

import pytest
import yaml

from ftamp import api
from ftamp.benchmarks import problem_names
from ftamp.errors import InputError, ProblemFileError

PROBLEMS = Path(__file__).resolve().parents[2] / "src" / "ftamp" / "benchmarks" / "problems"
BASE = yaml.safe_load((PROBLEMS / "pick_place.yaml").read_text())
# pick_place: block B (0.06 x 0.15 x 0.09) at (-0.3, 0.1) on the table, top face at z = 0.6


def pins(*parts: str) -> str:
    return "(?s)" + "".join(f"(?=.*{re.escape(p)})" for p in parts)


def write(tmp_path: Path, edit, name: str = "p.yaml") -> Path:
    d = copy.deepcopy(BASE)
    edit(d)
    p = tmp_path / name
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def block_c(gap: float):
    """A 6 cm cube C on the table, ``gap`` metres to the +x side of B."""
    def edit(d):
        d["objects"].append({"name": "C", "kind": "block", "size": [0.06, 0.06, 0.06],
                             "init_parent": "table",
                             "init_pose": {"at": [-0.3 + 0.03 + gap + 0.03, 0.1]}})
    return edit


def test_every_builtin_problem_passes_the_check():
    bad = {}
    for name in problem_names():
        rep = api.check(name)
        if not rep.ok:
            bad[name] = rep.lines()
    assert not bad, bad


def test_clean_problem_report():
    rep = api.check("pick_place")
    assert rep.ok and rep.findings == () and rep.margin == 0.01
    assert rep.checked["joint_limits"] == 7 and rep.checked["robot_pairs"] >= 3
    assert str(rep).startswith("ok: pick_place")


def test_objects_closer_than_the_margin(tmp_path):
    p = write(tmp_path, block_c(0.005))
    rep = api.check(p)
    assert not rep.ok
    (f,) = rep.findings
    assert f.kind == "clearance" and f.entities == ("B", "C")
    assert f.value == pytest.approx(0.005, abs=1e-6) and f.limit == 0.01
    assert f.field == "objects[1].init_pose"
    assert "'B'" in f.message and "'C'" in f.message and "5.0 mm" in f.message
    assert "collision margin is 10.0 mm" in f.message


def test_the_problems_own_margin_is_used(tmp_path):
    def edit(d):
        block_c(0.005)(d)
        d["settings"]["collision_margin"] = 0.004
    assert api.check(write(tmp_path, edit)).ok
    far = api.check(write(tmp_path, block_c(0.011), "far.yaml"))
    assert far.ok, far.lines()


def test_object_near_a_surface_it_does_not_rest_on(tmp_path):
    def edit(d):   # a shelf board 4 mm above the top of B (B's top at z = 0.69)
        d["surfaces"].append({"name": "shelf", "size": [0.3, 0.3, 0.02],
                              "pose": {"xyz": [-0.3, 0.1, 0.69 + 0.004 + 0.01]}})
    (f,) = api.check(write(tmp_path, edit)).findings
    assert f.kind == "clearance" and f.entities == ("B", "shelf")
    assert "'shelf' (surface)" in f.message and "4.0 mm apart" in f.message


def test_object_resting_on_its_support_and_on_a_block_is_allowed(tmp_path):
    def edit(d):
        d["objects"].append({"name": "C", "kind": "block", "size": [0.05, 0.05, 0.05],
                             "init_parent": "B", "init_pose": {"at": [0.0, 0.0]}})
    assert api.check(write(tmp_path, edit)).ok


def test_object_near_an_obstacle(tmp_path):
    def edit(d):   # a wall 4 mm to the -x side of B
        d["obstacles"] = [{"name": "wall", "size": [0.02, 0.5, 0.3],
                           "pose": {"xyz": [-0.3 - 0.03 - 0.004 - 0.01, 0.1, 0.75]}}]
    (f,) = api.check(write(tmp_path, edit)).findings
    assert f.entities == ("B", "wall") and "'wall' (obstacle)" in f.message


def test_robot_base_inside_the_table(tmp_path):
    def edit(d):
        d["robots"][0]["base"]["xyz"] = [0.0, -0.3, 0.5]   # 10 cm below the table top
    (f,) = api.check(write(tmp_path, edit)).findings
    assert f.kind == "robot_clearance" and f.entities == ("Q", "table")
    assert f.field == "robots[0].base" and f.value < -0.05
    assert "'Q' (robot, link panda_link0) and 'table' (surface) intersect by" in f.message


def test_robot_inside_another_robot(tmp_path):
    def edit(d):
        d["robots"].append({"name": "W", "kind": "panda",
                            "base": {"xyz": [0.1, -0.3, 0.6], "yaw_deg": 90}})
    fs = [f for f in api.check(write(tmp_path, edit)).findings if f.entities == ("Q", "W")]
    assert fs and fs[0].value < 0 and "(robot, link" in fs[0].message


def test_object_inside_the_robot(tmp_path):
    def edit(d):
        d["objects"][0]["init_pose"] = {"at": [0.0, -0.3]}   # B where Q's base stands
    fs = api.check(write(tmp_path, edit)).findings
    assert any(f.kind == "robot_clearance" and f.entities == ("Q", "B") for f in fs), fs


def test_q_init_outside_the_joint_limits(tmp_path):
    """Today the world model clips it silently; the check names joint, value and limits."""
    def edit(d):
        d["robots"][0]["q_init"][3] = 0.5   # panda_joint4 is in [-3.0718, -0.0698]
    (f,) = api.check(write(tmp_path, edit)).findings
    assert f.kind == "joint_limit" and f.entities == ("Q", "panda_joint4")
    assert f.value == 0.5 and f.limit == pytest.approx((-3.0718, -0.0698), abs=1e-4)
    assert f.field == "robots[0].q_init[3]"
    assert "panda_joint4 starts at 0.5000, outside its limits [-3.0718, -0.0698]" in f.message


def test_goal_on_a_non_placeable_surface_is_refused(tmp_path):
    def edit(d):
        d["surfaces"][1]["placeable"] = False
    with pytest.raises(ProblemFileError, match=pins("goal.parents.B", "red_table",
                                                    "is not placeable")):
        api.check(write(tmp_path, edit))


def test_solve_refuses_an_infeasible_initial_state_before_searching(tmp_path):
    from ftamp.validate.initial_state import InitialStateError

    p = write(tmp_path, block_c(0.005))
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=pins(str(p), "objects[1].init_pose", "'B'", "'C'",
                                              "5.0 mm apart", "collision margin is 10.0 mm")) as ei:
        api.solve(p, solver="single_plan", trajectory=False, out=tmp_path / "out")
    assert time.perf_counter() - t0 < 10.0
    assert isinstance(ei.value, InitialStateError) and not ei.value.report.ok
    assert not (tmp_path / "out").exists()
