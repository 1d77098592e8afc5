"""The loader's limits: a YAML alias bomb or a recursive alias is refused fast, a too-large file
before it is parsed; normal anchors still work; error messages never print the file's text."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

import ftamp.scene.loader as loader
from ftamp.errors import InputError, ProblemFileError
from ftamp.scene import load_problem, problem_from_text

PROBLEMS = Path(__file__).resolve().parents[2] / "src" / "ftamp" / "benchmarks" / "problems"

# "billion laughs": 9 levels of 9 aliases, 9^9 strings once expanded, in under 400 bytes
BOMB = ('a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
        + "".join(f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]\n"
                  for p, c in zip("abcdefgh", "bcdefghi")))


def pins(*parts: str) -> str:
    return "(?s)" + "".join(f"(?=.*{re.escape(p)})" for p in parts)


def test_alias_bomb_is_refused_fast_naming_the_file(tmp_path):
    assert len(BOMB.encode()) < 400
    p = tmp_path / "bomb.yaml"
    p.write_text(BOMB)
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=pins(str(p), "refused", "aliases are expanded")) as ei:
        load_problem(p)
    assert time.perf_counter() - t0 < 5.0
    assert ei.value.source == str(p)


def test_a_deep_bomb_with_few_aliases_is_refused_too():
    # two aliases per level, 40 levels: 80 aliases, 2^40 nodes once expanded
    text = "a0: &a0 [x, x]\n" + "".join(f"a{i}: &a{i} [*a{i - 1}, *a{i - 1}]\n"
                                        for i in range(1, 41))
    t0 = time.perf_counter()
    with pytest.raises(ProblemFileError, match=pins("deep.yaml", "aliases are expanded")):
        problem_from_text(text, source="deep.yaml")
    assert time.perf_counter() - t0 < 5.0


def test_recursive_alias_is_refused():
    with pytest.raises(ProblemFileError, match=pins("rec.yaml", "recursive YAML alias")):
        problem_from_text("a: &a [1, *a]\nname: x\n", source="rec.yaml")


def test_too_many_aliases_are_refused(monkeypatch):
    monkeypatch.setattr(loader, "MAX_ALIASES", 3)
    text = "c: &c [1, 2]\nd: [*c, *c, *c, *c]\n"
    with pytest.raises(ProblemFileError, match=pins("many.yaml", "more than 3 YAML aliases",
                                                    "line 2")):
        problem_from_text(text, source="many.yaml")


def test_a_file_with_a_few_anchors_still_loads(tmp_path):
    text = (PROBLEMS / "pick_place.yaml").read_text()
    for old, new in (("    size: [2.3, 1.24, 0.1]\n", "    size: &lab [2.3, 1.24, 0.1]\n"),
                     ("    color: [0.8, 0.8, 0.8]\n", "    color: &grey [0.8, 0.8, 0.8]\n"),
                     ("    color: [0.2, 0.4, 1.0]\n", "    color: *grey\n")):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    text += "obstacles:\n  - {name: wall, size: *lab, pose: {xyz: [0.0, 2.0, 0.55]}}\n"
    text = text.replace("obstacles: []\n", "")
    p = tmp_path / "anchors.yaml"
    p.write_text(text)
    prob = load_problem(p)
    assert prob.entity("B").color == (0.8, 0.8, 0.8) == prob.entity("table").color
    assert prob.entity("wall").size == (2.3, 1.24, 0.1) == prob.entity("table").size


def test_a_too_large_file_is_refused_before_parsing(tmp_path, monkeypatch):
    monkeypatch.setattr(loader, "MAX_FILE_BYTES", 2**20)
    p = tmp_path / "huge.yaml"
    p.write_text("name: x\n" + "# padding\n" * 200_000)
    with pytest.raises(ProblemFileError, match=pins(str(p), "refused: larger than 1 MiB")):
        load_problem(p)
    with pytest.raises(ProblemFileError, match=pins("text.yaml", "larger than 1 MiB")):
        problem_from_text(p.read_text(), source="text.yaml")


def test_a_folder_is_not_a_problem_file(tmp_path):
    with pytest.raises(ProblemFileError, match=pins(str(tmp_path), "is a folder")):
        load_problem(tmp_path)


SECRET = "s3cr3t_payload_" * 20


@pytest.mark.parametrize("name, text", [
    ("bad_syntax.yaml", f"name: x\nrobots: [\n  {SECRET}: [\n"),
    ("top_string.yaml", f"{SECRET}\n"),
    ("top_list.yaml", "".join(f"- {SECRET}{i}\n" for i in range(50))),
    ("bad_json.json", '{"name": "x", "robots": [' + f'"{SECRET}"' + ", }"),
    ("long_value.yaml", f"name: x\nrobots: {SECRET}\ngoal: {{robots: {{Q: free}}}}\n"),
    ("dup_key.yaml", f"name: x\n{SECRET}: 1\n{SECRET}: 2\n"),
])
def test_errors_do_not_print_the_file(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(ProblemFileError) as ei:
        load_problem(p)
    msg = str(ei.value)
    assert str(p) in msg
    assert SECRET not in msg, msg
    assert len(msg) < len(str(p)) + 400, msg
