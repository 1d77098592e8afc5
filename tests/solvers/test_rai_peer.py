"""The rai peer: the exporter (round trip of poses through rai's own forward kinematics), the
``rai_lgp`` solver (time limit, validation, ``unsupported``), its registry entry, and the
tight-packing family it is compared on.

Tests that run rai need its package ``robotic`` (``make peers``) and skip with that reason;
the export itself is text and is tested everywhere.
"""

from __future__ import annotations

import importlib.util
import math
import os
import time

import numpy as np
import pytest

from ftamp import api
from ftamp.benchmarks import named_problem, problem_names
from ftamp.benchmarks.generators import PACKED_SIZES, packed_problem
from ftamp.cli import EXIT_BAD_INPUT, main
from ftamp.errors import InputError, UnknownNameError
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.solvers import registry
from ftamp.solvers.base import SolverConfig
from ftamp.symbolic import validate_plan
from ftamp.solvers.peers.rai_export import (Unsupported, export_domain, gripper_offset,
                                            rai_plan_to_ours, robot_frame)

HAVE_RAI = importlib.util.find_spec("robotic") is not None


def _domain(name):
    return domain_from_problem(named_problem(name))


# -- the export (text; no rai needed) -----------------------------------------------------------

def test_export_lists_every_collision_pair_but_the_mounts():
    d = _domain("two_robot_stack")
    e = export_domain(d)
    pairs = set(e.pairs)
    q_bodies = [f"Q_{b.name}" for b in d.world.robots["Q"].model.collision_bodies]
    w_bodies = [f"W_{b.name}" for b in d.world.robots["W"].model.collision_bodies]
    assert len(q_bodies) == 11
    # robot-robot: every body of Q against every body of W
    assert all((a, b) in pairs for a in q_bodies for b in w_bodies)
    # robot-object and object-object
    assert all((a, x) in pairs for a in q_bodies for x in ("A", "B"))
    assert ("A", "B") in pairs and ("A", "table") in pairs
    # arm links 2.. against the table they stand on; links 0 and 1 (the mount) are not
    assert ("Q_panda_link2", "table") in pairs and ("Q_panda_link3", "table") in pairs
    assert ("Q_panda_link0", "table") not in pairs and ("Q_panda_link1", "table") not in pairs
    assert f"coll: [{e.pairs[0][0]} {e.pairs[0][1]}" in e.lgp
    assert "genericCollisions: false" in e.lgp
    assert 'terminal: "(goalReached)"' in e.lgp and "(on A B)" in e.fol
    # the FOL allows exactly our grounded operators
    assert "(canHand Q_gripper W_gripper B)" in e.fol and "(canPick Q_gripper B)" in e.fol
    assert "(canPlace W_gripper B A)" in e.fol


@pytest.mark.parametrize("name,action", [("work_1", "push"), ("field_1", "move")])
def test_inexpressible_actions_are_unsupported_by_name(name, action):
    with pytest.raises(Unsupported) as exc:
        export_domain(_domain(name))
    assert exc.value.action == action
    assert isinstance(exc.value, InputError) and action in str(exc.value)


def test_unknown_geometry_is_refused():
    with pytest.raises(InputError, match="geometry"):
        export_domain(_domain("pick_place"), geometry="voxels")


def test_rai_decisions_map_to_our_plan():
    d = _domain("two_robot_stack")
    e = export_domain(d)
    plan = rai_plan_to_ours(d, [["pick_touch", "B", "table", "Q_gripper"],
                                ["handover", "B", "Q_gripper", "W_gripper"],
                                ["place_straightOn", "B", "W_gripper", "A"]], e.grippers)
    assert plan == ["pick B Q B_init", "handover B Q W", "place B W A"]
    assert validate_plan(d.task, plan).valid
    with pytest.raises(InputError, match="plan\\[0\\]"):
        rai_plan_to_ours(d, [["push", "B", "Q_gripper"]], e.grippers)


# -- the registry -----------------------------------------------------------------------------

def test_rai_lgp_is_listed_only_where_robotic_imports(monkeypatch):
    real = importlib.util.find_spec

    def absent(name, *a, **k):
        return None if name == "robotic" else real(name, *a, **k)

    monkeypatch.setattr(importlib.util, "find_spec", absent)
    assert "rai_lgp" not in registry.solver_names()
    with pytest.raises(UnknownNameError, match="make peers") as exc:
        registry.get_solver("rai_lgp")
    assert "robotic" in str(exc.value)
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a, **k: object() if name == "robotic" else real(name, *a, **k))
    assert "rai_lgp" in registry.solver_names()
    assert registry.get_solver("rai_lgp").name == "rai_lgp"


# -- rai itself ---------------------------------------------------------------------------------

@pytest.mark.peers
@pytest.mark.parametrize("name", ["pick_place", "two_robot_stack"])
def test_round_trip_of_poses_through_rai_fk(name, tmp_path):
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    import pinocchio as pin
    import robotic as ry

    d = _domain(name)
    e = export_domain(d)
    e.write(tmp_path)
    C = ry.Config()
    C.addFile(str(tmp_path / "scene.g"))
    rng = np.random.default_rng(7)
    worst = 0.0
    for r, ent in d.world.robots.items():
        model = ent.model
        for _ in range(5):
            q = model.random_configuration(rng)
            C.setJointState(q, list(e.joints[r]))
            data = model.model.createData()
            pin.forwardKinematics(model.model, data, q)
            pin.updateFramePlacements(model.model, data)
            for j in range(1, model.model.njoints):
                T = data.oMi[j].homogeneous
                f = C.getFrame(robot_frame(r, model.model.names[j]))
                worst = max(worst, np.abs(f.getPosition() - T[:3, 3]).max(),
                            np.abs(f.getRotationMatrix() - T[:3, :3]).max())
            G = model.frame_pose(q, model.gripper_frame).homogeneous @ gripper_offset()
            g = C.getFrame(f"{r}_gripper")
            worst = max(worst, np.abs(g.getPosition() - G[:3, 3]).max(),
                        np.abs(g.getRotationMatrix() - G[:3, :3]).max())
    for x, o in d.world.objects.items():
        f = C.getFrame(x)
        worst = max(worst, np.abs(f.getPosition() - o.init_pose[:3, 3]).max(),
                    np.abs(f.getRotationMatrix() - o.init_pose[:3, :3]).max())
    assert worst <= 1e-6


def _children() -> list[int]:
    me = os.getpid()
    out = []
    for p in os.listdir("/proc"):
        if p.isdigit():
            try:
                stat = open(f"/proc/{p}/stat").read()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == me:
                out.append(int(p))
    return out


@pytest.mark.peers
@pytest.mark.parametrize("limit", [1.5])
def test_time_limit_kills_rai_and_leaves_no_process(limit):
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    before = set(_children())
    t0 = time.perf_counter()
    sol = registry.get_solver("rai_lgp").solve(_domain("two_robot_stack"),
                                               SolverConfig(time_limit=limit),
                                               problem_name="two_robot_stack")
    took = time.perf_counter() - t0
    assert sol.status == "timeout" and not sol.solved
    assert took < limit + 5.0
    assert set(_children()) <= before


def test_cli_answers_unsupported_with_exit_2(capsys):
    code = main(["solve", "work_1", "--solver", "rai_lgp", "--time-limit", "5"])
    _, err = capsys.readouterr()
    assert code == EXIT_BAD_INPUT
    # with rai: the action it cannot express; without: how to install it
    assert ("unsupported" in err and "push" in err) if HAVE_RAI else "make peers" in err


@pytest.mark.peers
@pytest.mark.slow
def test_rai_lgp_motion_goes_through_our_validator():
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    d = _domain("pick_place")
    sol = registry.get_solver("rai_lgp").solve(d, SolverConfig(time_limit=100.0),
                                               problem_name="pick_place")
    assert sol.plan == ["pick B Q B_init", "place B Q red_table"]
    assert len(sol.keyframes) == 3 and len(sol.trajectories) == 2
    assert "validated" in sol.stats and "rai_feasible" in sol.stats
    rep = api.validate(named_problem("pick_place"), sol) if sol.solved else None
    assert sol.solved == bool(sol.stats["validated"])
    if rep is not None:
        assert rep.ok


# -- the tight-packing family -------------------------------------------------------------------

def test_packed_family_is_listed_and_tight():
    names = problem_names()
    assert [f"packed_{n}" for n in PACKED_SIZES] == [n for n in names if n.startswith("packed_")]
    for n in (3, 5, 8):
        p = packed_problem(n)
        pad = next(s for s in p.surfaces if s.name == "pack")
        # centres 6 cm apart (5 cm cubes + the 1 cm margin) with 1 cm of play in all
        assert pad.size[0] == pytest.approx((n - 1) * 0.06 + 0.01)
        assert len(p.robots) == (1 if n <= 5 else 2)
        assert api.check(p).ok
    for n in PACKED_SIZES:
        # every cube starts where a gripper reaches it without touching another (packed_6..8
        # once started with two cubes 7 cm apart, neither of which could be picked)
        at = [tuple(o.init_pose.xyz[:2]) for o in packed_problem(n).objects]
        gaps = [math.dist(a, b) for k, a in enumerate(at) for b in at[k + 1:]]
        assert min(gaps) > 0.15, (n, min(gaps))
    with pytest.raises(InputError, match="n_blocks"):
        packed_problem(9)


@pytest.mark.slow
def test_packed_3_solves_and_validates_with_fnpp_trng():
    p = named_problem("packed_3")
    sol = api.solve(p, "fnpp_trng", seed=0, time_limit=100.0)
    assert sol.solved
    assert api.validate(p, sol).ok


@pytest.mark.peers
def test_exported_gripper_has_rais_gripper_convention():
    """The exported ``<R>_gripper`` sits in the flange frame as rai's own Panda's ``gripper``
    does (z back out of the fingers, x the finger axis); only the depth differs (rai 0.2105 m,
    the URDF's tool point 0.2104 m)."""
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    import robotic as ry

    from ftamp.robots.panda import panda

    C = ry.Config()
    C.addFile(ry.raiPath("panda/panda.g"))
    j7, g = C.getFrame("panda_joint7"), C.getFrame("gripper")
    rai_R = j7.getRotationMatrix().T @ g.getRotationMatrix()
    r = panda("Q")
    k = r.fk(r.home)
    ours = np.linalg.inv(k.frame_matrix("panda_link7")) @ k.frame_matrix("panda_hand_tcp") \
        @ gripper_offset()
    assert np.abs(ours[:3, :3] - rai_R).max() < 1e-5
    assert ours[:3, 3] == pytest.approx([0.0, 0.0, 0.2104], abs=1e-6)


@pytest.mark.peers
def test_memory_limit_ends_the_run_with_an_error_and_no_process():
    """A limit rai's process cannot work under (64 MiB of address space) is applied to it: the
    run ends unsolved (the interpreter fails an allocation, or stalls until the deadline kills
    it), nothing left running."""
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    before = set(_children())
    sol = registry.get_solver("rai_lgp").solve(
        _domain("pick_place"), SolverConfig(time_limit=5.0, options={"memory_mb": 64}),
        problem_name="pick_place")
    assert sol.status in ("error", "timeout") and not sol.solved and not sol.keyframes
    assert set(_children()) <= before


def test_each_kind_of_problem_exports_or_is_unsupported_by_name():
    """No partial export: a problem gives the whole export or an ``Unsupported`` naming the
    action (push, move, picking a stack). One problem of each family (all of them: 21 s)."""
    seen = {}
    for n in ("pick_place", "lab_3", "hanoi_0", "packed_6", "tower_6", "meta_transfer_obs",
              "work_1", "field_2", "blocks_0"):
        try:
            e = export_domain(_domain(n))
        except Unsupported as exc:
            seen[n] = exc.action
            continue
        assert e.pairs and "world: {}" in e.scene and "Rule reachGoal" in e.fol
    assert seen["work_1"] == "push" and seen["field_2"] == "move"
    assert seen["blocks_0"] == "pick (stacks: true)"
    assert not any(n.startswith(("lab_", "packed_", "hanoi_")) for n in seen)


@pytest.mark.peers
@pytest.mark.parametrize("name", ["lab_1", "hanoi_0", "packed_6"])
def test_rai_reads_the_export(name, tmp_path):
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    import robotic as ry

    e = export_domain(_domain(name))
    e.write(tmp_path)
    C = ry.Config()
    C.addFile(str(tmp_path / "scene.g"))
    ry.default_LGP_TAMP_Abstraction(C, str(tmp_path / "problem.lgp"))   # raises on a bad file
    for a, b in e.pairs[:5]:
        assert C.eval(ry.FS.distance, [a, b])[0].shape == (1,)


def test_box_pick_is_rais_pick_box():
    d = _domain("packed_3")
    e = export_domain(d, pick="box")
    assert "DecisionRule pick_box {" in e.fol and "pick_touch" not in e.fol
    assert rai_plan_to_ours(d, [["pick_box", "c0", "table", "Q_gripper"]],
                            e.grippers) == ["pick c0 Q c0_init"]
    with pytest.raises(InputError, match="pick"):
        export_domain(d, pick="suction")
    from ftamp.solvers.peers.rai_lgp import RaiLGPOptions   # no rai import

    with pytest.raises(InputError, match="options.pick"):
        RaiLGPOptions().parse({"pick": "suction"}, solver="rai_lgp")


@pytest.mark.peers
@pytest.mark.slow
def test_rai_runs_are_deterministic_per_seed():
    if not HAVE_RAI:
        pytest.skip("rai's robotic is not installed (make peers)")
    d = _domain("pick_place")
    a, b = (registry.get_solver("rai_lgp").solve(d, SolverConfig(time_limit=100.0, seed=3))
            for _ in range(2))
    assert a.plan == b.plan and a.status == b.status
    assert np.allclose(np.asarray(a.trajectories[0]["Q"]), np.asarray(b.trajectories[0]["Q"]))
