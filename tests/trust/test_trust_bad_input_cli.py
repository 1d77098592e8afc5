"""Bad input through the command line: exit code 2, exactly one message line on stderr that names
the file, the field and the value, no traceback, nothing on stdout, ``--out`` not created.

tests/cli covers a malformed value, unknown solver/problem names and a non-integer seed;
tests/scene covers the loader's messages field by field. Here: every kind of bad *file* seen
from the CLI (at the file-descriptor level, so that output of native libraries counts too), and
bad numeric options.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from ftamp.cli import EXIT_BAD_INPUT, main
from trust_helpers import PICK_PLACE

BASE = PICK_PLACE.read_text()


def _variant(old: str, new: str, *, drop_q_init: bool = False) -> str:
    assert old in BASE, old
    text = BASE.replace(old, new, 1)
    if drop_q_init:
        text = "\n".join(ln for ln in text.splitlines() if "q_init:" not in ln) + "\n"
    return text


# (id, file text, substrings the one error line must contain)
CASES = [
    ("malformed_yaml", _variant("size: [0.06, 0.15, 0.09]", "size: [0.06, 0.15, 0.09"),
     ["YAML syntax error", "line "]),
    ("unknown_field", _variant("    color: [0.2, 0.4, 1.0]", "    colour: [0.2, 0.4, 1.0]"),
     ["objects[0].colour", "'colour'", "unknown field"]),
    ("unknown_reference", _variant("init_parent: table", "init_parent: tabel"),
     ["objects[0].init_parent", "'tabel'", "unknown entity"]),
    ("unknown_goal_reference", _variant("parents: {B: red_table}", "parents: {B: blue_table}"),
     ["goal.parents.B", "'blue_table'"]),
    ("wrong_type", _variant("collision_margin: 0.01", "collision_margin: small"),
     ["settings.collision_margin", "'small'", "number"]),
    ("wrong_type_list", _variant("q_init: [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.78]",
                                 "q_init: zero"), ["robots[0].q_init", "'zero'"]),
    ("urdf_missing_file", _variant("    kind: panda", "    kind: urdf\n    urdf: models/missing.urdf",
                                   drop_q_init=True),
     ["robots[0].urdf", "missing.urdf", "not found"]),
]


def _check_bad_input(capfd, tmp_path: Path, problem_file: Path, must: list[str], *extra: str,
                      named: Path | None = None):
    out = tmp_path / "never"
    code = main(["solve", str(problem_file), "--out", str(out), "--json", "--no-trajectory",
                 "--time-limit", "5", *extra])
    so, se = capfd.readouterr()
    lines = se.splitlines()
    assert code == EXIT_BAD_INPUT, se
    assert "Traceback" not in se and "internal error" not in se
    assert len(lines) == 1, f"expected one stderr line, got {lines!r}"
    assert lines[0].startswith("ftamp: error: ")
    assert str(named or problem_file) in lines[0]
    for m in must:
        assert m in lines[0], (m, lines[0])
    assert so == ""
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name != "models"] == [problem_file.name]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_problem_file_exit_2_one_line(capfd, tmp_path, case):
    _, text, must = case
    p = tmp_path / "problem.yaml"
    p.write_text(text)
    _check_bad_input(capfd, tmp_path, p, must)


def test_bad_json_problem_file(capfd, tmp_path):
    p = tmp_path / "problem.json"
    p.write_text('{"name": "x", "robots": [{"name": "Q", "kind": "panda"}], "goal": ')
    _check_bad_input(capfd, tmp_path, p, ["JSON syntax error"])


def test_missing_problem_file(capfd, tmp_path):
    p = tmp_path / "nowhere" / "problem.yaml"
    out = tmp_path / "never"
    code = main(["solve", str(p), "--out", str(out), "--json"])
    so, se = capfd.readouterr()
    assert code == EXIT_BAD_INPUT and so == "" and not out.exists()
    assert len(se.splitlines()) == 1 and str(p) in se and "not found" in se


@pytest.mark.xfail(strict=True, reason="BUG: a URDF file that is not valid XML makes urdfdom "
                   "(C++) print 'Error: Error=XML_ERROR_PARSING ...' and 'at line 103 in "
                   ".../model.cpp' to fd 2 before the CLI's own message: three stderr lines, "
                   "not one (the exit code 2 and the message itself are right)")
def test_unparsable_urdf_exit_2_one_line(capfd, tmp_path):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "garbage.urdf").write_text("not xml at all <")
    p = tmp_path / "problem.yaml"
    p.write_text(_variant("    kind: panda", "    kind: urdf\n    urdf: models/garbage.urdf",
                          drop_q_init=True))
    _check_bad_input(capfd, tmp_path, p, ["urdf"], named=tmp_path / "models" / "garbage.urdf")


def test_urdf_without_joints_exit_2(capfd, tmp_path):
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "tiny.urdf").write_text(
        "<robot name='r'><link name='base'/></robot>")
    p = tmp_path / "problem.yaml"
    p.write_text(_variant("    kind: panda", "    kind: urdf\n    urdf: models/tiny.urdf",
                          drop_q_init=True))
    _check_bad_input(capfd, tmp_path, p, ["urdf"], named=tmp_path / "models" / "tiny.urdf")


@pytest.mark.parametrize("option,value", [("--time-limit", "0"), ("--time-limit", "-1"),
                                          ("--time-limit", "nan"), ("--seed", "1.5"),
                                          ("--time-limit", "abc"), ("--nlp-workers", "0"),
                                          ("--nlp-workers", "two")])
def test_bad_numeric_options_exit_2(capfd, tmp_path, option, value):
    out = tmp_path / "never"
    code = main(["solve", "pick_place", "--out", str(out), "--json", option, value])
    so, se = capfd.readouterr()
    assert code == EXIT_BAD_INPUT, se
    assert so == "" and not out.exists() and "Traceback" not in se
    assert len(se.splitlines()) == 1 and value in se


def test_negative_seed_is_bad_input_or_works(capfd, tmp_path):
    out = tmp_path / "o"
    code = main(["solve", "pick_place", "--json", "--no-trajectory", "--quiet", "--seed", "-1",
                 "--out", str(out)])
    so, se = capfd.readouterr()
    assert "Traceback" not in se
    assert code in (0, EXIT_BAD_INPUT), se
    if code == EXIT_BAD_INPUT:
        assert not out.exists() and "seed" in se and len(se.splitlines()) == 1


def test_out_is_a_file_exit_2_and_file_kept(capfd, tmp_path):
    f = tmp_path / "afile"
    f.write_text("keep me")
    code = main(["solve", "pick_place", "--out", str(f), "--json"])
    so, se = capfd.readouterr()
    assert code == EXIT_BAD_INPUT and so == "" and "--out" in se and str(f) in se
    assert len(se.splitlines()) == 1
    assert f.read_text() == "keep me"
