"""What a new user hits on the command line: ``ftamp check``, an infeasible initial state given
to ``ftamp solve``, ``--time-limit inf``, an alias bomb, and SOLUTION arguments that are a
problem file, a folder, binary or unreadable (exit 2 with a message, never a traceback)."""

from __future__ import annotations

import copy
import json
import os
import time
from pathlib import Path

import pytest
import yaml

from ftamp import cli
from ftamp.benchmarks import problem_path
from ftamp.cli import EXIT_BAD_INPUT, EXIT_SOLVED, main

BASE = yaml.safe_load(problem_path("pick_place").read_text())


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _near(tmp_path: Path, gap: float = 0.005) -> Path:
    """pick_place with a cube C ``gap`` metres beside block B."""
    d = copy.deepcopy(BASE)
    d["objects"].append({"name": "C", "kind": "block", "size": [0.06, 0.06, 0.06],
                         "init_parent": "table", "init_pose": {"at": [-0.3 + 0.06 + gap, 0.1]}})
    d["robots"][0]["q_init"][3] = 0.5
    p = tmp_path / "near.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def test_check_clean_problem_exits_0(capsys):
    code, out, err = _run(capsys, "check", "pick_place")
    assert code == EXIT_SOLVED, err
    assert out.startswith("ok: pick_place") and "collision margin 10.0 mm" in out
    assert err == ""


def test_check_prints_one_line_per_finding_and_exits_2(capsys, tmp_path):
    p = _near(tmp_path)
    code, out, err = _run(capsys, "check", p)
    assert code == EXIT_BAD_INPUT
    lines = out.splitlines()
    assert len(lines) == 2, out
    assert lines[0] == (f"{p}: robots[0].q_init[3]: [joint_limit] 'Q' (robot) joint panda_joint4 "
                        f"starts at 0.5000, outside its limits [-3.0718, -0.0698]")
    assert lines[1] == (f"{p}: objects[1].init_pose: [clearance] 'B' (object) and 'C' (object) "
                        f"are 5.0 mm apart; the collision margin is 10.0 mm")
    assert "2 problems in the initial state" in err and "Traceback" not in err


def test_check_json(capsys, tmp_path):
    code, out, _ = _run(capsys, "check", _near(tmp_path), "--json")
    assert code == EXIT_BAD_INPUT
    d = json.loads(out)
    assert d["ok"] is False and d["collision_margin"] == 0.01
    assert [f["kind"] for f in d["findings"]] == ["joint_limit", "clearance"]
    assert d["findings"][1]["entities"] == ["B", "C"]


def test_check_of_a_malformed_file_exits_2(capsys, tmp_path):
    d = copy.deepcopy(BASE)
    d["surfaces"][1]["placeable"] = False
    p = tmp_path / "goal.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    code, out, err = _run(capsys, "check", p)
    assert code == EXIT_BAD_INPUT and out == ""
    assert str(p) in err and "goal.parents.B" in err and "is not placeable" in err


def test_solve_of_an_infeasible_initial_state_exits_2_and_writes_nothing(capsys, tmp_path):
    p = _near(tmp_path)
    out_dir = tmp_path / "out"
    t0 = time.perf_counter()
    code, out, err = _run(capsys, "solve", p, "--out", out_dir, "--solver", "single_plan",
                          "--no-trajectory", "--quiet")
    assert code == EXIT_BAD_INPUT, err
    assert time.perf_counter() - t0 < 20.0
    assert str(p) in err and "infeasible initial state" in err
    assert "'B' (object) and 'C' (object) are 5.0 mm apart; the collision margin is 10.0 mm" in err
    assert "panda_joint4" in err and "geometrically infeasible" not in err
    assert not out_dir.exists()


@pytest.mark.parametrize("value", ["inf", "nan", "-1", "0"])
def test_time_limit_must_be_finite_and_positive(capsys, value):
    code, out, err = _run(capsys, "solve", "pick_place", "--time-limit", value)
    assert code == EXIT_BAD_INPUT
    assert "--time-limit" in err and "finite" in err and repr(value) in err


def test_alias_bomb_exits_2_fast(capsys, tmp_path):
    p = tmp_path / "bomb.yaml"
    p.write_text('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
                 + "".join(f"{c}: &{c} [" + ",".join([f"*{q}"] * 9) + "]\n"
                           for q, c in zip("abcdefgh", "bcdefghi")))
    t0 = time.perf_counter()
    code, _, err = _run(capsys, "check", p)
    assert code == EXIT_BAD_INPUT and time.perf_counter() - t0 < 5.0
    assert str(p) in err and "refused" in err


# -- SOLUTION arguments that are not solutions ----------------------------------------------------
@pytest.mark.parametrize("cmd", ["validate", "show"])
def test_a_problem_file_given_as_solution(capsys, tmp_path, cmd):
    yml = problem_path("pick_place")
    code, out, err = _run(capsys, cmd, yml)
    assert code == EXIT_BAD_INPUT
    assert str(yml) in err and "this is a problem file" in err and "ftamp check" in err
    js = tmp_path / "problem.json"
    js.write_text(json.dumps(BASE))
    code, out, err = _run(capsys, cmd, js)
    assert code == EXIT_BAD_INPUT and "this is a problem file" in err


@pytest.mark.parametrize("cmd", ["validate", "show"])
def test_a_folder_binary_or_unreadable_solution_exits_2(capsys, tmp_path, monkeypatch, cmd):
    code, _, err = _run(capsys, cmd, tmp_path)
    assert code == EXIT_BAD_INPUT and "is a folder" in err and "Traceback" not in err
    b = tmp_path / "solution.json"
    b.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe" * 10)
    code, _, err = _run(capsys, cmd, b)
    assert code == EXIT_BAD_INPUT and "not UTF-8" in err and "Traceback" not in err
    b.write_bytes(b'{"format": "ftamp-solution/1"\x00}')
    code, _, err = _run(capsys, cmd, b)
    assert code == EXIT_BAD_INPUT and "binary" in err and "Traceback" not in err
    u = tmp_path / "locked.json"
    u.write_text("{}")
    u.chmod(0)
    if hasattr(os, "geteuid") and os.geteuid() == 0:   # root reads anything: make it fail
        def denied(*a, **k):
            raise PermissionError(13, "Permission denied")
        monkeypatch.setattr(cli, "open", denied, raising=False)
    code, _, err = _run(capsys, cmd, u)
    assert code == EXIT_BAD_INPUT and "cannot read the solution file: Permission denied" in err
    assert "Traceback" not in err


def test_invalid_json_solution_does_not_print_the_file(capsys, tmp_path):
    secret = "s3cr3t_payload_" * 20
    p = tmp_path / "solution.json"
    p.write_text('{"format": "ftamp-solution/1", "plan": [' + f'"{secret}" "x"' + "]}")
    code, _, err = _run(capsys, "validate", p)
    assert code == EXIT_BAD_INPUT and str(p) in err
    assert secret not in err and "Traceback" not in err
