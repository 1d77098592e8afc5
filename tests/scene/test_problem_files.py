"""Problem model and file format: valid files, conventions, round trips, every error case."""

from __future__ import annotations

import copy
import math
import os
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from ftamp.errors import ProblemFileError, UnknownNameError
from ftamp.scene import (
    PANDA_HOME_Q, ActionSpec, Goal, ObjectSpec, Pose, Problem, RobotSpec, Settings, SurfaceSpec,
    dump_problem, load_problem, problem_from_dict, problem_from_text,
)

PROBLEMS = Path(__file__).resolve().parents[2] / "src" / "ftamp" / "benchmarks" / "problems"
ALL_FILES = sorted(PROBLEMS.glob("*.yaml"))


def base_dict(name: str = "two_robot_stack") -> dict:
    return yaml.safe_load((PROBLEMS / f"{name}.yaml").read_text())


def write(tmp_path: Path, d, name: str = "p.yaml") -> Path:
    p = tmp_path / name
    p.write_text(d if isinstance(d, str) else yaml.safe_dump(d, sort_keys=False))
    return p


def pins(*parts: str) -> str:
    """A ``pytest.raises`` ``match=`` pattern: the message contains every one of ``parts``
    (literally, in any order)."""
    return "(?s)" + "".join(f"(?=.*{re.escape(p)})" for p in parts)


def expect_error(tmp_path, d, field, value_part=None, msg_part=None, name="p.yaml"):
    path = write(tmp_path, d, name)
    parts = [str(path)] + [p for p in (field and f"field '{field}'", value_part, msg_part) if p]
    with pytest.raises(ProblemFileError, match=pins(*parts)) as ei:
        load_problem(path)
    e = ei.value
    assert e.source == str(path)
    assert str(path) in str(e)
    assert e.field == field, str(e)
    if field is not None:
        assert f"field '{field}'" in str(e)
    if value_part is not None:
        assert value_part in repr(e.value), str(e)
        assert value_part in str(e)
    if msg_part is not None:
        assert msg_part in str(e), str(e)
    return e


# ------------------------------------------------------------------------------------------
# valid files and conventions
# ------------------------------------------------------------------------------------------

def test_example_files_exist():
    names = {p.stem for p in ALL_FILES}
    assert {"pick_place", "two_robot_stack"} <= names


@pytest.mark.parametrize("path", ALL_FILES, ids=lambda p: p.stem)
def test_example_files_load(path):
    p = load_problem(path)
    assert p.source == str(path)
    assert p.robots and not p.goal.is_empty()


def test_pick_place_content():
    p = load_problem(PROBLEMS / "pick_place.yaml")
    assert p.object_names == ["B"] and p.robot_names == ["Q"]
    b = p.entity("B")
    assert b.kind == "block" and b.size == (0.06, 0.15, 0.09)
    assert p.goal.parents_dict() == {"B": "red_table"}
    assert p.goal.robots_dict() == {"Q": "free"}
    T = p.initial_world_pose("B")
    np.testing.assert_allclose(T[:3, 3], [-0.3, 0.1, 0.6 + 0.045])
    q = p.entity("Q")
    assert q.q_home == PANDA_HOME_Q
    base = p.initial_world_pose("Q")
    # yaw 90°: the robot's x axis points along world +y
    np.testing.assert_allclose(base[:3, 0], [0, 1, 0], atol=1e-12)
    red = p.entity("red_table")
    reach = np.linalg.norm(np.asarray(red.pose.xyz[:2]) - np.asarray(q.base.xyz[:2]))
    assert reach < 0.85
    assert p.action("pick").robots == ("Q",) and p.action("handover") is None
    assert p.grasp_models("B") == ("top", "two_finger")


def test_two_robot_stack_geometry_makes_handover_necessary():
    p = load_problem(PROBLEMS / "two_robot_stack.yaml")
    assert p.goal.parents_dict() == {"B": "A"}
    assert set(p.action_names) == {"pick", "place", "handover"}
    q, w = p.entity("Q"), p.entity("W")
    np.testing.assert_allclose(q.base.xyz, [-0.4, -0.3, 0.6])
    np.testing.assert_allclose(w.base.xyz, [0.4, -0.3, 0.6])
    np.testing.assert_allclose(q.base.rpy(), [0, 0, math.pi / 2], atol=1e-12)
    table = p.entity("table")
    assert table.size == (2.3, 1.24, 0.1)
    assert table.top_frame()[2, 3] == pytest.approx(0.6)

    def dist(robot, obj):
        return float(np.linalg.norm(p.initial_world_pose(obj)[:3, 3] - np.asarray(robot.base.xyz)))

    assert dist(q, "A") > 1.0 and dist(w, "A") < 0.7      # A out of Q's reach (~0.85), W reaches
    assert dist(q, "B") < 0.7 and dist(w, "B") > 1.0
    mid = np.array([0.0, 0.0, 0.8])                        # a handover point both reach
    assert all(np.linalg.norm(mid - np.asarray(r.base.xyz)) < 0.7 for r in (q, w))
    assert p.parent_values("B") == ["B_init", "table", "Q", "W", "A"]


def test_pose_forms_agree():
    yaw = Pose.from_yaw((1, 2, 3), 0.7)
    rpy = Pose.from_rpy((1, 2, 3), (0, 0, 0.7))
    np.testing.assert_allclose(yaw.matrix(), rpy.matrix(), atol=1e-15)
    q = Pose((1, 2, 3), (2 * math.cos(0.35), 0, 0, 2 * math.sin(0.35)))   # normalised
    np.testing.assert_allclose(q.matrix(), yaw.matrix(), atol=1e-15)
    assert Pose((0, 0, 0), (-1, 0, 0, 0)) == Pose()                       # w >= 0
    r = Pose.from_rpy((0, 0, 0), (0.1, -0.2, 0.3))
    np.testing.assert_allclose(r.rpy(), (0.1, -0.2, 0.3), atol=1e-12)
    Rx = np.array([[1, 0, 0], [0, math.cos(0.1), -math.sin(0.1)], [0, math.sin(0.1), math.cos(0.1)]])
    Ry = np.array([[math.cos(-0.2), 0, math.sin(-0.2)], [0, 1, 0], [-math.sin(-0.2), 0, math.cos(-0.2)]])
    Rz = np.array([[math.cos(0.3), -math.sin(0.3), 0], [math.sin(0.3), math.cos(0.3), 0], [0, 0, 1]])
    np.testing.assert_allclose(r.rotation(), Rz @ Ry @ Rx, atol=1e-12)
    np.testing.assert_allclose(Pose.from_matrix(r.matrix()).matrix(), r.matrix(), atol=1e-12)
    np.testing.assert_allclose((yaw @ r).matrix(), yaw.matrix() @ r.matrix(), atol=1e-12)
    assert "yaw=0.7" in repr(yaw)


def test_stacked_and_rotated_initial_poses(tmp_path):
    d = base_dict()
    d["surfaces"][0]["pose"] = {"xyz": [0.0, 0.0, 0.55], "yaw_deg": 90}   # rotated table
    d["objects"][1]["init_parent"] = "A"
    d["objects"][1]["init_pose"] = {"at": [0.0, 0.0], "yaw_deg": 90}
    d["objects"][0]["init_pose"] = {"at": [0.15, -0.3]}                   # in table axes
    d["objects"].append({"name": "Ball", "kind": "ball", "size": 0.03, "init_parent": "table",
                         "init_pose": {"at": [-0.3, 0.2]}})
    d["objects"].append({"name": "Stick", "kind": "stick", "size": [0.4, 0.01],
                         "init_parent": "table", "init_pose": {"at": [0.3, 0.5]}})
    p = load_problem(write(tmp_path, d))
    TA = p.initial_world_pose("A")
    np.testing.assert_allclose(TA[:3, 3], [0.3, 0.15, 0.645], atol=1e-12)   # Rz(90°)·(0.15, -0.3)
    TB = p.initial_world_pose("B")
    np.testing.assert_allclose(TB[:3, 3], [0.3, 0.15, 0.6 + 0.09 + 0.045], atol=1e-12)
    np.testing.assert_allclose(TB[:3, 0], [-1, 0, 0], atol=1e-12)           # 90° + 90°
    np.testing.assert_allclose(p.initial_world_pose("Ball")[2, 3], 0.63)
    stick = p.entity("Stick")
    assert stick.is_capsule and stick.rest_height == 0.01
    axis = (p.initial_world_pose("Stick") @ stick.shape_offset())[:3, 2]
    np.testing.assert_allclose(np.abs(axis), [0, 1, 0], atol=1e-12)          # lies flat
    assert p.names("ball") == ["Ball"] and p.names("stick") == ["Stick"]
    assert "Stick" in p.parent_values("Ball") and "Stick" not in p.parent_values("A")
    assert p.grasp_models("Ball") == ("touch",)


def test_entity_and_names():
    p = load_problem(PROBLEMS / "two_robot_stack.yaml")
    assert p.entity("A").name == "A" and p.kind_of("W") == "robot" and p.kind_of("zz") is None
    assert p.names() == ["Q", "W", "table", "A", "B"]
    assert p.names("block") == ["A", "B"] and p.names("placeable") == ["table"]
    with pytest.raises(UnknownNameError, match="did you mean 'table'"):
        p.entity("tabel")
    with pytest.raises(UnknownNameError, match=r"unknown entity kind \(did you mean 'robot'\?\)"):
        p.names("robotz")
    assert "two_robot_stack" in repr(p) and "RobotSpec(name='Q'" in repr(p.robots[0])


def test_json_same_schema(tmp_path):
    import json

    d = base_dict("pick_place")
    p_yaml = load_problem(PROBLEMS / "pick_place.yaml")
    path = tmp_path / "p.json"
    path.write_text(json.dumps(d))
    assert load_problem(path) == p_yaml


def test_yaml_floats_exponent_and_defaults(tmp_path):
    text = """
name: tiny
robots: [{name: R}]
surfaces: [{name: t, size: [1, 1, 0.1], pose: [0, 0, 0]}]
objects: [{name: X, kind: ball, size: 5e-2, init_parent: t}]
goal: {robots: {R: free}}
settings: {collision_margin: 1e-3}
"""
    p = load_problem(write(tmp_path, text))
    assert p.entity("X").size == (0.05,)
    assert p.settings.collision_margin == 0.001 and p.settings.waypoints_per_phase == 20
    assert p.action_names == ["pick", "place"]
    assert p.entity("R").kind == "panda" and p.entity("R").base == Pose()
    np.testing.assert_allclose(p.initial_world_pose("X")[:3, 3], [0, 0, 0.1])


# ------------------------------------------------------------------------------------------
# round trip
# ------------------------------------------------------------------------------------------

def rich_problem(tmp_path) -> Problem:
    urdf = tmp_path / "robot.urdf"
    urdf.write_text("<robot name='r'/>")
    robots = (
        RobotSpec("Q", "panda", Pose.from_yaw((-0.4, -0.3, 0.6), math.pi / 2), q_init=[0.1] * 7),
        RobotSpec("M", "mobile_panda", Pose.from_yaw((1.5, 0.2, 0.0), 0.1234567891234),
                  base_limits=((-3, 3), (-2, 2)), gripper_frame="gripper"),
        RobotSpec("U", "urdf", Pose.from_rpy((0, 1.5, 0.0), (0.1, 0.2, 0.3)), urdf=str(urdf)),
    )
    surfaces = (SurfaceSpec("table", (2.3, 1.24, 0.1), Pose((0, 0, 0.55))),
                SurfaceSpec("shelf", (0.4, 0.4, 0.02), Pose.from_rpy((3, 0, 0.5), (0.0, 0.0, 1e-3)),
                            placeable=False, color=(0.1, 0.2, 0.3, 0.5)))
    objects = (
        ObjectSpec.resting("A", "block", (0.06, 0.15, 0.09), "table", (0.5, 0.1), yaw=0.3),
        ObjectSpec.resting("B", "block", (0.06, 0.15, 0.09), "A", (0.0, 0.0)),
        ObjectSpec("C", "block", (0.05, 0.05, 0.05), "table",
                   Pose.from_rpy((-0.5, 0.2, 0.04), (0.0, 0.3, 0.0))),
        ObjectSpec.resting("S", "stick", (0.4, 0.01), "table", (-0.5, -0.4), color=(1, 0, 0)),
        ObjectSpec.resting("Ball", "ball", 0.03, "table", (0.9, 0.5)),
    )
    actions = (ActionSpec("pick", pairs={"Q": ["A", "B"]}, top_only=True),
               ActionSpec("place", targets=["table", "A"], capacity={"table": 3}),
               ActionSpec("handover", robots=["Q", "U"]), ActionSpec("push", tools=["S"]),
               ActionSpec("move", robots=["M"]))
    return Problem("rich", robots=robots, surfaces=surfaces, objects=objects,
                   goal=Goal({"B": "table", "A": "Q", "Ball": "S", "C": "C_init"}, {"M": "free"}),
                   actions=actions, settings=Settings(0.02, 7, {"S": ["two_finger", "top"]}),
                   description="all features")


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_round_trip_rich(tmp_path, suffix):
    p = rich_problem(tmp_path)
    out = tmp_path / "sub"
    out.mkdir()
    path = dump_problem(p, out / f"rich{suffix}")
    q = load_problem(path)
    assert q == p
    assert q.entity("U").urdf == p.entity("U").urdf
    assert load_problem(dump_problem(q, out / f"again{suffix}")) == p
    assert problem_from_dict(p.to_dict(), source="mem") == p


@pytest.mark.parametrize("path", ALL_FILES, ids=lambda p: p.stem)
def test_round_trip_examples(tmp_path, path):
    p = load_problem(path)
    assert load_problem(dump_problem(p, tmp_path / "x.yaml")) == p
    assert load_problem(dump_problem(p, tmp_path / "x.json")) == p
    text = (tmp_path / "x.yaml").read_text()
    assert "at:" in text and "quat" not in text                            # short forms kept


def test_equality_is_sensitive(tmp_path):
    p = rich_problem(tmp_path)
    d = p.to_dict()
    d["objects"][0]["init_pose"]["at"][0] += 1e-9
    assert problem_from_dict(d) != p


# ------------------------------------------------------------------------------------------
# errors
# ------------------------------------------------------------------------------------------

def test_yaml_syntax_error_reports_line(tmp_path):
    text = (PROBLEMS / "two_robot_stack.yaml").read_text().replace("goal:\n  parents: {B: A}",
                                                                  "goal:\n  parents: {B: A\n")
    expect_error(tmp_path, text, None, msg_part="YAML syntax error at line")


def test_truncated_and_empty_files(tmp_path):
    expect_error(tmp_path, "", None, msg_part="empty")
    expect_error(tmp_path, "- a\n- b\n", None, msg_part="must be a mapping")
    expect_error(tmp_path, "name: x\nrobots: [{name: R\n", None,
                 msg_part="YAML syntax error at line 3")


def test_duplicate_key_reports_line(tmp_path):
    expect_error(tmp_path, "name: a\nname: b\nrobots: []\ngoal: {}\n", None,
                 msg_part="line 2, column 1: found duplicate key 'name'")


def test_missing_file():
    with pytest.raises(ProblemFileError, match="not found"):
        load_problem("/nonexistent/problem.yaml")


def mutate(path_fn):
    d = base_dict()
    path_fn(d)
    return d


ERROR_CASES = [
    # unknown fields with suggestions
    ("unknown_top", lambda d: d.update(robts=[]), "robts", "'robts'", "did you mean 'robots'"),
    ("unknown_object_key", lambda d: d["objects"][1].update(szie=[1, 1, 1]), "objects[1].szie",
     "'szie'", "did you mean 'size'"),
    ("unknown_pose_key", lambda d: d["robots"][0]["base"].update(yaw_dge=3), "robots[0].base.yaw_dge",
     "'yaw_dge'", "did you mean 'yaw_deg'"),
    ("unknown_action", lambda d: d["actions"].update(pik={}), "actions.pik", "'pik'",
     "did you mean 'pick'"),
    ("unknown_restriction", lambda d: d["actions"]["pick"].update(target=["table"]),
     "actions.pick.target", "'target'", "known fields"),
    # missing required fields
    ("missing_name", lambda d: d.pop("name"), "name", None, "missing required field 'name'"),
    ("missing_size", lambda d: d["objects"][0].pop("size"), "objects[0].size", None,
     "missing required field"),
    ("missing_robot_name", lambda d: d["robots"][1].pop("name"), "robots[1].name", None, "missing"),
    ("missing_goal", lambda d: d.pop("goal"), "goal", None, "missing"),
    ("missing_xyz", lambda d: d["surfaces"][0].update(pose={"yaw": 1.0}), "surfaces[0].pose.xyz",
     None, "missing"),
    # wrong types
    ("size_string", lambda d: d["objects"][1].update(size="big"), "objects[1].size", "'big'",
     "list of numbers"),
    ("size_entry_string", lambda d: d["objects"][1].update(size=[0.1, "x", 0.1]),
     "objects[1].size[1]", "'x'", "must be a number"),
    ("size_bool", lambda d: d["objects"][1].update(size=[0.1, True, 0.1]), "objects[1].size[1]",
     "True", "must be a number"),
    ("robots_not_list", lambda d: d.update(robots={"Q": 1}), "robots", "'Q'", "must be a list"),
    ("name_number", lambda d: d["objects"][0].update(name=12), "objects[0].name", "12",
     "must be a string"),
    ("name_bool", lambda d: d["objects"][0].update(name=True), "objects[0].name", "True", "quote"),
    ("placeable_str", lambda d: d["surfaces"][0].update(placeable="yes please"),
     "surfaces[0].placeable", "'yes please'", "true or false"),
    ("waypoints_float", lambda d: d.update(settings={"waypoints_per_phase": 2.5}),
     "settings.waypoints_per_phase", "2.5", "integer"),
    ("xyz_len", lambda d: d["robots"][0]["base"].update(xyz=[1, 2]), "robots[0].base.xyz", "[1, 2]",
     "3 entries"),
    ("nan", lambda d: d["robots"][0]["base"].update(xyz=[1, float("nan"), 0]),
     "robots[0].base.xyz[1]", "nan", "finite"),
    ("goal_parents_list", lambda d: d["goal"].update(parents=["A"]), "goal.parents", "['A']",
     "mapping"),
    ("q_init_len", lambda d: d["robots"][0].update(q_init=[0, 0, 0]), "robots[0].q_init",
     "[0, 0, 0]", "7 entries"),
    # non-positive sizes
    ("size_zero", lambda d: d["objects"][1].update(size=[0.06, 0.0, 0.09]), "objects[1].size[1]",
     "0.0", "positive"),
    ("size_negative_surface", lambda d: d["surfaces"][0].update(size=[2.3, -1, 0.1]),
     "surfaces[0].size[1]", "-1", "positive"),
    ("ball_radius_negative", lambda d: d["objects"][1].update(kind="ball", size=-0.1),
     "objects[1].size[0]", "-0.1", "positive"),
    # duplicates
    ("duplicate_object", lambda d: d["objects"][1].update(name="A"), "objects[1].name", "'A'",
     "duplicate name, already used by objects[0]"),
    ("duplicate_across_kinds", lambda d: d["objects"][1].update(name="Q"), "objects[1].name", "'Q'",
     "already used by robots[0]"),
    ("duplicate_case", lambda d: d["objects"][1].update(name="a"), "objects[1].name", "'a'",
     "case-insensitive"),
    # bad names
    ("name_reserved_init", lambda d: d["objects"][1].update(name="B_init"), "objects[1].name",
     "'B_init'", "_init"),
    ("name_reserved_free", lambda d: d["robots"][1].update(name="free"), "robots[1].name", "'free'",
     "reserved"),
    ("name_chars", lambda d: d["objects"][1].update(name="my block"), "objects[1].name",
     "'my block'", "must match"),
    # references
    ("init_parent_unknown", lambda d: d["objects"][1].update(init_parent="tabel"),
     "objects[1].init_parent", "'tabel'", "did you mean 'table'"),
    ("init_parent_self", lambda d: d["objects"][1].update(init_parent="B"), "objects[1].init_parent",
     "'B'", "itself"),
    ("init_parent_robot", lambda d: d["objects"][1].update(init_parent="Q"),
     "objects[1].init_parent", "'Q'", "not on a robot"),
    ("init_parent_cycle", lambda d: (d["objects"][0].update(init_parent="B"),
                                     d["objects"][1].update(init_parent="A")),
     "objects[0].init_parent", "'B'", "cycle"),
    ("goal_unknown_object", lambda d: d["goal"].update(parents={"C": "A"}), "goal.parents.C", "'C'",
     "unknown object"),
    ("goal_over_robot", lambda d: d["goal"].update(parents={"Q": "A"}), "goal.parents.Q", "'Q'",
     "not a movable object"),
    ("goal_unknown_value", lambda d: d["goal"].update(parents={"B": "Aa"}), "goal.parents.B", "'Aa'",
     "unknown entity"),
    ("goal_self", lambda d: d["goal"].update(parents={"B": "B"}), "goal.parents.B", "'B'",
     "on itself"),
    ("goal_other_init", lambda d: d["goal"].update(parents={"B": "A_init"}), "goal.parents.B",
     "'A_init'", "only 'B_init'"),
    ("goal_not_placeable", lambda d: (d["surfaces"][0].update(placeable=False),
                                      d["goal"].update(parents={"B": "table"})),
     "goal.parents.B", "'table'", "not placeable"),
    ("goal_robot_unknown", lambda d: d["goal"].update(robots={"X": "free"}), "goal.robots.X", "'X'",
     "unknown robot"),
    ("goal_robot_value", lambda d: d["goal"].update(robots={"Q": "empty"}), "goal.robots.Q",
     "'empty'", "one of"),
    ("goal_empty", lambda d: d.update(goal={}), "goal", "{}", "empty"),
    ("action_robot_unknown", lambda d: d["actions"]["pick"].update(robots=["Q", "V"]),
     "actions.pick.robots[1]", "'V'", "not a robot"),
    ("action_pairs_object", lambda d: d["actions"]["pick"].update(pairs={"Q": ["B", "Z"]}),
     "actions.pick.pairs.Q[1]", "'Z'", "not a movable object"),
    ("action_pairs_robot", lambda d: d["actions"]["pick"].update(pairs={"T": ["B"]}),
     "actions.pick.pairs.T", "'T'", "not a robot"),
    ("action_target", lambda d: d["actions"]["place"].update(targets=["Q"]),
     "actions.place.targets[0]", "'Q'", "placeable surface or block"),
    ("action_capacity", lambda d: d["actions"]["place"].update(capacity={"table": 0}),
     "actions.place.capacity.table", "0", ">= 1"),
    ("action_field_not_taken", lambda d: d["actions"].update(move={"objects": ["A"]}),
     "actions.move.objects", "'objects'", "known fields"),
    ("move_fixed_robot", lambda d: d["actions"].update(move={"robots": ["Q"]}),
     "actions.move.robots[0]", "'Q'", "mobile robot"),
    ("push_tool_not_stick", lambda d: d["actions"].update(push={"tools": ["A"]}),
     "actions.push.tools[0]", "'A'", "stick"),
    ("grasp_unknown_object", lambda d: d.update(settings={"grasps": {"Z": ["top"]}}),
     "settings.grasps.Z", "'Z'", "unknown object"),
    ("grasp_unknown_model", lambda d: d.update(settings={"grasps": {"A": ["pinch"]}}),
     "settings.grasps.A[0]", "'pinch'", "unknown grasp model"),
    # kinds
    ("robot_kind", lambda d: d["robots"][0].update(kind="pandas"), "robots[0].kind", "'pandas'",
     "did you mean 'panda'"),
    ("object_kind", lambda d: d["objects"][0].update(kind="blok"), "objects[0].kind", "'blok'",
     "did you mean 'block'"),
    ("urdf_for_panda", lambda d: d["robots"][0].update(urdf="x.urdf"), "robots[0].urdf", "x.urdf",
     "only for robots of kind 'urdf'"),
    ("urdf_missing_path", lambda d: d["robots"][0].update(kind="urdf"), "robots[0].urdf", None,
     "needs a 'urdf' path"),
    ("urdf_not_found", lambda d: d["robots"][0].update(kind="urdf", urdf="no/such.urdf"),
     "robots[0].urdf", "such.urdf", "URDF file not found"),
    ("base_limits_fixed", lambda d: d["robots"][0].update(base_limits=[[0, 1], [0, 1]]),
     "robots[0].base_limits", "[[0, 1], [0, 1]]", "only for robots of kind 'mobile_panda'"),
    ("base_outside_limits", lambda d: d["robots"][0].update(kind="mobile_panda",
                                                           base_limits=[[0, 1], [-1, 1]]),
     "robots[0].base_limits[0]", "[0.0, 1.0]", "outside"),
    # overlaps
    ("objects_overlap", lambda d: d["objects"][1].update(init_pose={"at": [0.74, 0.16]}),
     "objects[1].init_pose", "Pose", "intersects object 'A'"),
    ("object_in_table", lambda d: d["objects"][1].update(init_pose={"xyz": [-0.75, 0.15, 0.03]}),
     "objects[1].init_pose", "Pose", "intersects surface 'table'"),
    ("object_in_obstacle", lambda d: d.update(obstacles=[{"name": "wall", "size": [0.1, 0.1, 0.3],
                                                          "pose": [-0.72, 0.15, 0.75]}]),
     "objects[1].init_pose", "Pose", "intersects obstacle 'wall'"),
    ("object_off_parent", lambda d: d["objects"][1].update(init_pose={"at": [-1.3, 0.15]}),
     "objects[1].init_pose", "Pose", "off the top face of 'table'"),
    ("two_rotations", lambda d: d["objects"][1].update(init_pose={"at": [0, 0], "yaw": 1,
                                                                  "yaw_deg": 3}),
     "objects[1].init_pose.yaw_deg", "3", "at most one rotation"),
    ("at_and_xyz", lambda d: d["objects"][1].update(init_pose={"at": [0, 0], "xyz": [0, 0, 0]}),
     "objects[1].init_pose.at", "[0, 0]", "not both"),
    ("at_with_rpy", lambda d: d["objects"][1].update(init_pose={"at": [0, 0], "rpy": [0, 1, 0]}),
     "objects[1].init_pose.rpy", "[0, 1, 0]", "only takes 'yaw'"),
    ("zero_quat", lambda d: d["robots"][0].update(base={"xyz": [0, 0, 0], "quat": [0, 0, 0, 0]}),
     "robots[0].base.quat", "(0.0, 0.0, 0.0, 0.0)", "non-zero"),
    ("format_version", lambda d: d.update(format="ftamp-problem/9"), "format", "'ftamp-problem/9'",
     "unsupported format"),
]


@pytest.mark.parametrize("case", ERROR_CASES, ids=[c[0] for c in ERROR_CASES])
def test_error_cases(tmp_path, case):
    _, fn, field, value_part, msg_part = case
    expect_error(tmp_path, mutate(fn), field, value_part, msg_part)


def test_touching_within_a_millimetre_is_fine(tmp_path):
    d = base_dict()
    # B's side touches A's side (A at x = 0.75, both 0.06 wide): 0.5 mm interpenetration
    d["objects"][1]["init_pose"] = {"at": [0.75 - 0.06 + 0.0005, 0.15]}
    load_problem(write(tmp_path, d))
    d["objects"][1]["init_pose"] = {"at": [0.75 - 0.06 + 0.0015, 0.15]}
    expect_error(tmp_path, d, "objects[1].init_pose", None, "intersects object 'A'")


def test_error_line_numbers(tmp_path):
    text = (PROBLEMS / "two_robot_stack.yaml").read_text()
    text = text.replace("init_parent: table\n    init_pose: {at: [-0.75",
                        "init_parent: tabel\n    init_pose: {at: [-0.75")
    e = expect_error(tmp_path, text, "objects[1].init_parent", "'tabel'")
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "tabel" in ln)
    assert f"(line {line})" in str(e)


def test_json_errors(tmp_path):
    expect_error(tmp_path, '{"name": "x", "robots": [', None, msg_part="JSON syntax error at line 1",
                 name="p.json")
    expect_error(tmp_path, '{"name": "x", "name": "y"}', None, msg_part="duplicate key",
                 name="p.json")


def test_urdf_relative_to_file(tmp_path):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "r.urdf").write_text("<robot name='r'/>")
    d = base_dict()
    d["robots"][0].update(kind="urdf", urdf="models/r.urdf")
    p = load_problem(write(tmp_path, d))
    assert p.entity("Q").urdf == str(tmp_path / "models" / "r.urdf")
    assert p.entity("Q").q_home is None


def test_unreachable_goal_is_not_a_loader_error(tmp_path):
    d = base_dict()
    d["goal"] = {"parents": {"A": "B", "B": "A"}}           # a cycle: the planner reports it
    load_problem(write(tmp_path, d))


def test_programmatic_construction_validates():
    with pytest.raises(ProblemFileError, match="positive"):
        SurfaceSpec("t", (1, 0, 1), Pose())
    with pytest.raises(ProblemFileError, match="does not take"):
        ActionSpec("move", top_only=True)
    with pytest.raises(ProblemFileError, match="at least one robot"):
        Problem("p", robots=(), objects=(), goal=Goal(robots={"R": "free"}))
    with pytest.raises(ProblemFileError, match="field 'objects\\[0\\].init_parent'"):
        Problem("p", robots=(RobotSpec("R"),), goal=Goal({"X": "R"}),
                objects=(ObjectSpec.resting("X", "block", (1, 1, 1), "nowhere"),))
    src = problem_from_text("name: a\nrobots: [{name: R}]\ngoal: {robots: {R: full}}\n")
    assert src.source == "<string>" and copy.deepcopy(src) == src
