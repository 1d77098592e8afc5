"""The independent validator on the real pick_place solution and on corrupted copies of it."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

import ftamp.benchmarks
from ftamp.errors import InputError
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.solution import Solution, matrix_to_pose7
from ftamp.validate import KINDS, ValidationReport, ValidationTolerances, validate_solution


def _set_pose(sol, k, x, T):
    sol.keyframes[k]["objects"][x] = matrix_to_pose7(T)


def _find(report, kind, step=None, entities=None):
    out = [v for v in report.violations if v.kind == kind and (step is None or v.step == step)
           and (entities is None or tuple(v.entities) == tuple(entities))]
    assert out, f"no {kind} violation at step {step} for {entities}:\n{report}"
    return out


# -- the real solution -------------------------------------------------------------------------
def test_real_solution_is_valid(pp_domain, pp_solution):
    r = validate_solution(pp_domain, pp_solution)
    assert r.ok, str(r)
    assert isinstance(r, ValidationReport) and r.violations == []
    # everything was actually looked at
    assert r.checked["grasps"] == 1 and r.checked["placements"] == 1
    assert r.checked["init_poses"] == 1 and r.checked["continuity"] == 2
    assert r.checked["trajectory_phases"] == 2
    W = len(pp_solution.trajectories[0]["Q"])
    # 4 sub-steps per waypoint interval, both phases
    assert r.checked["trajectory_collision_configs"] == 2 * (4 * (W - 1) + 1)
    assert r.checked["joint_limit_configs"] == 3 + 2 * W
    assert 0 < r.metrics["max_joint_step"] < 1.0
    assert r.metrics["min_distance_trajectories"] > -ValidationTolerances().penetration
    assert "VALID" in str(r)


def test_keyframes_only_solution_is_valid(pp_domain, pp_keyframes):
    assert pp_keyframes.trajectories == []
    r = validate_solution(pp_domain, pp_keyframes)
    assert r.ok, str(r)
    assert r.checked.get("trajectory_phases", 0) == 0
    assert r.checked["grasps"] == 1


def test_saved_and_loaded_solution_is_valid(pp_domain, pp_solution, tmp_path):
    loaded = Solution.load(pp_solution.save(tmp_path / "s.json"))
    assert validate_solution(pp_domain, loaded).ok


# -- corrupted copies ----------------------------------------------------------------------------
def test_object_shifted_at_pick_keyframe(pp_domain, pp_solution):
    T = pp_solution.object_pose(1, "B")
    T[0, 3] += 0.02
    _set_pose(pp_solution, 1, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    assert not r.ok
    v = _find(r, "pose_continuity", 1, ("B", "B_init"))[0]
    assert v.magnitude == pytest.approx(0.02 - ValidationTolerances().pose_pos, abs=1e-4)
    # the grasp relative pose no longer matches the one carried to the place keyframe
    _find(r, "pose_continuity", 2, ("B", "Q"))


def test_object_shifted_on_the_support(pp_domain, pp_solution):
    T = pp_solution.object_pose(2, "B")
    T[1, 3] += 0.02
    _set_pose(pp_solution, 2, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    _find(r, "pose_continuity", 2, ("B", "Q"))
    assert not r.of_kind("placement")          # still a stable placement, just not where it was carried


def test_grasp_broken_object_rotated_in_gripper(pp_domain, pp_solution):
    T = pp_solution.object_pose(1, "B")
    Rz = pin.utils.rotate("z", np.pi / 2)
    T[:3, :3] = Rz @ T[:3, :3]                 # fingers now close across the 15 cm side
    _set_pose(pp_solution, 1, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "grasp", 1, ("B", "Q"))[0]
    assert "wider than the opening" in v.message
    assert v.magnitude == pytest.approx(0.15 - 0.08 - 1e-3, abs=1e-3)


def test_placement_floating(pp_domain, pp_solution):
    T = pp_solution.object_pose(2, "B")
    T[2, 3] += 0.01
    _set_pose(pp_solution, 2, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "placement", 2, ("B", "red_table"))[0]
    assert "height" in v.message
    assert v.magnitude == pytest.approx(0.01 - ValidationTolerances().placement_height, abs=5e-4)


def test_placement_off_the_face(pp_domain, pp_solution):
    T = pp_solution.object_pose(2, "B")
    T[0, 3] -= 0.2                             # centre of mass beyond the red table's edge
    _set_pose(pp_solution, 2, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    assert "centre of mass" in _find(r, "placement", 2, ("B", "red_table"))[0].message


def test_placement_tilted(pp_domain, pp_solution):
    T = pp_solution.object_pose(2, "B")
    T[:3, :3] = T[:3, :3] @ pin.utils.rotate("x", np.radians(5))
    _set_pose(pp_solution, 2, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "placement", 2, ("B", "red_table"))[0]
    assert "tilted" in v.message or "height" in v.message


def test_joint_beyond_limit(pp_domain, pp_solution):
    model = pp_domain.world.robots["Q"].model
    q = list(pp_solution.keyframes[1]["robots"]["Q"])
    q[3] = model.upper[3] + 0.05
    pp_solution.keyframes[1]["robots"]["Q"] = q
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "joint_limit", 1, ("Q", model.joint_names[3]))
    assert v[0].waypoint is None and v[0].magnitude == pytest.approx(0.05)


def test_waypoint_beyond_limit(pp_domain, pp_solution):
    model = pp_domain.world.robots["Q"].model
    pp_solution.trajectories[0]["Q"][5][0] = model.lower[0] - 0.1
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "joint_limit", 1, ("Q", model.joint_names[0]))[0]
    assert v.waypoint == 5


def test_waypoint_driven_into_the_table(pp_domain, pp_solution):
    wp = pp_solution.trajectories[1]["Q"]
    q = list(wp[10])
    q[1] += 0.6
    q[3] += 0.6                                # shoulder down, elbow open: the hand hits the table
    wp[10] = q
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "collision", 2, ("Q", "table"))[0]
    assert 9 < v.waypoint < 11 and v.magnitude > 0.02
    # the block held in that hand goes into the table too
    _find(r, "collision", 2, ("B", "table"))
    # keyframes are untouched
    assert all(c.step == 2 and c.waypoint is not None for c in r.of_kind("collision"))


def test_collision_at_a_keyframe(pp_domain, pp_solution):
    # a second placement of the block inside the robot's base: not allowed by any contact rule
    T = pp_solution.object_pose(0, "B")
    T[:3, 3] = [0.0, -0.3, 0.65]
    for k in (0, 1):
        _set_pose(pp_solution, k, "B", T)
    r = validate_solution(pp_domain, pp_solution)
    _find(r, "collision", 0, ("Q", "B"))
    _find(r, "init_pose", 0, ("B",))


def test_invalid_plan_step(pp_domain, pp_solution):
    pp_solution.plan[1] = "pick B Q B_init"    # already held: not applicable
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "plan", 1, ("pick B Q B_init",))[0]
    assert "not applicable" in v.message


def test_unknown_operator(pp_domain, pp_solution):
    pp_solution.plan[0] = "teleport B"
    r = validate_solution(pp_domain, pp_solution)
    assert "unknown operator" in _find(r, "plan", 0)[0].message


def test_goal_not_reached(pp_domain, pp_solution):
    pp_solution = dataclasses.replace(pp_solution, plan=pp_solution.plan[:1])
    r = validate_solution(pp_domain, pp_solution)
    _find(r, "goal", 1)
    _find(r, "states", None)                   # 3 states for a 1-step plan


def test_states_not_matching_plan(pp_domain, pp_solution):
    pp_solution.states[1]["robot_Q"] = "free"
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "states", 1, ("robot_Q",))[0]
    assert "replay 'full'" in v.message
    assert not r.of_kind("plan")


def test_trajectory_start_not_at_keyframe(pp_domain, pp_solution):
    pp_solution.trajectories[1]["Q"][0][2] += 0.05
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "trajectory_boundary", 2, ("Q",))[0]
    assert v.waypoint == 0 and v.magnitude == pytest.approx(0.05 - 1e-3, abs=1e-6)
    assert "first waypoint" in v.message


def test_trajectory_end_not_at_keyframe(pp_domain, pp_solution):
    pp_solution.trajectories[0]["Q"][-1][6] -= 0.1
    r = validate_solution(pp_domain, pp_solution)
    v = _find(r, "trajectory_boundary", 1, ("Q",))[0]
    assert "last waypoint" in v.message


def test_max_joint_step_threshold(pp_domain, pp_solution):
    r0 = validate_solution(pp_domain, pp_solution)
    step = r0.metrics["max_joint_step"]
    r = validate_solution(pp_domain, pp_solution, ValidationTolerances(max_joint_step=0.5 * step))
    assert r.of_kind("joint_step")
    assert validate_solution(pp_domain, pp_solution, ValidationTolerances(max_joint_step=2 * step)).ok


# -- malformed solutions and misuse ------------------------------------------------------------------
def test_malformed_solution_is_data_not_exception(pp_domain, pp_solution):
    pp_solution.keyframes[1]["robots"]["Q"] = [float("nan")] * 7
    pp_solution.trajectories[0]["Q"] = [[0.0] * 3]
    r = validate_solution(pp_domain, pp_solution)
    assert not r.ok and r.of_kind("structure")
    assert all(v.kind in KINDS for v in r.violations)


def test_missing_trajectory_phase(pp_domain, pp_solution):
    pp_solution.trajectories.pop()
    r = validate_solution(pp_domain, pp_solution)
    assert "trajectory phases" in _find(r, "structure")[0].message


def test_unsolved_status(pp_domain, pp_solution):
    pp_solution = dataclasses.replace(pp_solution, status="timeout")
    _find(validate_solution(pp_domain, pp_solution), "status")


def test_solution_of_another_problem_raises(pp_solution):
    other = domain_from_problem(load_problem(ftamp.benchmarks.problem_path("two_robot_stack")))
    with pytest.raises(InputError, match="the solution's robots are not those of this problem") as e:
        validate_solution(other, pp_solution)
    assert e.value.field.startswith("keyframes[0].")


def test_misuse_raises(pp_domain, pp_solution):
    with pytest.raises(InputError, match="value 'dict': expected a ftamp.solution.Solution"):
        validate_solution(pp_domain, pp_solution.to_dict())
    with pytest.raises(InputError, match=r"tol\.penetration', value -1\.0: tolerance must be a finite"):
        validate_solution(pp_domain, pp_solution, tol=ValidationTolerances(penetration=-1.0))


def test_violation_str_is_readable(pp_domain, pp_solution):
    pp_solution.states[2]["parent_B"] = "table"
    r = validate_solution(pp_domain, pp_solution)
    text = str(r)
    assert text.startswith("INVALID") and "[states] step 2 (parent_B)" in text
    assert "placement" in text                   # the geometry follows the solution's own states


def test_validator_shares_no_code_with_the_solvers():
    import ast
    import pathlib

    import ftamp.validate as fv

    forbidden = ("ftamp.constraints", "ftamp.nlp", "ftamp.pntc.builder", "ftamp.solvers")
    for f in pathlib.Path(fv.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not [n for n in names if n.startswith(forbidden)], (f.name, names)


def test_phases_checked_in_workers_give_the_same_report(pp_domain, pp_solution):
    """``workers=2``: the phases' geometric checks run in forked processes; violations (in
    phase order), counts and metrics are those of the serial run."""
    from ftamp.parallel import fork_available

    wp = pp_solution.trajectories[1]["Q"]
    q = list(wp[10])
    q[1] += 0.6
    q[3] += 0.6                                # phase 2: the hand hits the table
    wp[10] = q
    model = pp_domain.world.robots["Q"].model
    pp_solution.trajectories[0]["Q"][5][0] = model.lower[0] - 0.1   # phase 1: a joint limit
    serial = validate_solution(pp_domain, pp_solution)
    par = validate_solution(pp_domain, pp_solution, workers=2)
    assert not serial.ok and {v.kind for v in serial.violations} >= {"collision", "joint_limit"}
    assert [str(v) for v in par.violations] == [str(v) for v in serial.violations]
    assert par.checked == serial.checked and par.checked["trajectory_collision_configs"] > 0
    assert par.metrics == serial.metrics


def test_far_pairs_bounded_give_the_report_of_exact_distances(pp_domain, pp_solution, monkeypatch):
    """Pairs the bounding spheres prove ≥ ``EXACT_BELOW`` apart skip coal: the violations and
    the (near) minimum distances are those of measuring every pair exactly."""
    import ftamp.validate.validator as V

    wp = pp_solution.trajectories[1]["Q"]
    q = list(wp[10])
    q[1] += 0.6
    q[3] += 0.6                                # phase 2: the hand hits the table
    wp[10] = q
    limit = V.EXACT_BELOW
    assert limit is not None and limit > 0
    bounded = validate_solution(pp_domain, pp_solution)
    monkeypatch.setattr(V, "EXACT_BELOW", None)
    exact = validate_solution(pp_domain, pp_solution)
    assert not exact.ok and [str(v) for v in bounded.violations] == [str(v) for v in exact.violations]
    assert bounded.checked == exact.checked
    for key in ("min_distance_keyframes", "min_distance_trajectories"):
        assert exact.metrics[key] < limit            # contacts: the minima are near pairs
        assert bounded.metrics[key] == pytest.approx(exact.metrics[key], abs=1e-12)


def test_distance_bound_is_a_lower_bound_of_coal():
    """The validator's vectorised bounds (boxes against the other body's bounding sphere,
    spheres otherwise) never exceed coal's distance where they are positive (they only prove
    pairs apart), in either order of a pair."""
    from ftamp.geometry.shapes import Box, Capsule, Sphere
    from ftamp.validate.geometry_checks import shape_distance
    from ftamp.validate.validator import _distance_bounds

    rng = np.random.default_rng(5)
    shapes = [Box((0.6, 0.4, 0.05)), Box((0.05, 0.05, 0.05)), Sphere(0.03), Capsule(0.015, 0.4)]
    geometry = (np.array([isinstance(s, Box) for s in shapes]),
                np.array([s.half_extents if isinstance(s, Box) else np.zeros(3) for s in shapes]),
                np.array([s.bounding_radius for s in shapes]))

    def pose():
        T = np.eye(4)
        T[:3, :3] = pin.exp3(rng.normal(size=3))
        T[:3, 3] = rng.normal(scale=0.4, size=3)
        return T

    tight = 0
    for _ in range(100):
        T = np.array([pose() for _ in shapes])
        ia, ib = np.array([(a, b) for a in range(4) for b in range(4) if a != b]).T
        lb = _distance_bounds(geometry, T, ia, ib)
        for n, (a, b) in enumerate(zip(ia, ib)):
            d = shape_distance(shapes[a], T[a], shapes[b], T[b])
            assert lb[n] <= max(d, 0.0) + 1e-9
            tight += 0 < lb[n] and lb[n] > d - 0.05
    assert tight > 50  # not vacuous: many positive bounds within 5 cm of the distance