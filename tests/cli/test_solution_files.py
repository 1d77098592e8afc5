"""Solutions as self-contained files: the problem is embedded with its hash; a problem file
given later is compared with it; nothing falls back silently to a built-in of the same name."""

from __future__ import annotations

import dataclasses
import json
import shutil

import pytest

from ftamp import api
from ftamp.benchmarks import problem_path
from ftamp.cli import EXIT_BAD_INPUT, main
from ftamp.errors import InputError
from ftamp.solution import Solution


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """pick_place copied to a folder of its own, solved (keyframes), the folder then removed."""
    d = tmp_path_factory.mktemp("prob")
    f = d / "my_pick.yaml"
    shutil.copy(problem_path("pick_place"), f)
    sol = api.solve(f, trajectory=False, time_limit=60)
    assert sol.solved
    out = tmp_path_factory.mktemp("sol") / "solution.json"
    sol.save(out)
    original = f.read_text()
    shutil.rmtree(d)
    return out, sol, original


def test_a_solution_file_embeds_its_problem(solved):
    path, sol, _ = solved
    d = json.loads(path.read_text())
    assert d["problem_data"]["name"] == "pick_place" and d["problem_sha256"]
    assert d["problem_file"].endswith("my_pick.yaml")
    again = Solution.load(path)
    assert again == sol
    # the problem file is gone: the embedded problem is used, the same one
    prob = api.solution_problem(again)
    assert prob == api.load("pick_place") and api.validate(prob, again).ok


def test_validate_and_show_work_from_another_folder_without_the_file(solved, capsys, tmp_path,
                                                                      monkeypatch):
    path, _, _ = solved
    monkeypatch.chdir(tmp_path)
    assert main(["validate", str(path)]) == 0
    assert "valid" in capsys.readouterr().out
    assert main(["show", str(path), "--out", str(tmp_path / "v.html")]) == 0
    assert (tmp_path / "v.html").stat().st_size > 0


def test_a_changed_problem_file_is_refused(solved, tmp_path, capsys):
    path, _, original = solved
    changed = tmp_path / "my_pick.yaml"
    changed.write_text(original.replace("[-0.3, 0.1]", "[-0.3, 0.12]"))
    with pytest.raises(InputError, match="differs from the one this solution was solved for"):
        api.solution_problem(Solution.load(path), changed)
    assert main(["validate", str(path), "--problem", str(changed)]) == EXIT_BAD_INPUT
    assert "differs" in capsys.readouterr().err
    same = tmp_path / "same.yaml"
    same.write_text(original)
    assert api.solution_problem(Solution.load(path), same) == api.load("pick_place")


def test_no_silent_fallback_to_a_builtin_of_the_same_name(solved):
    _, sol, _ = solved
    # an old-style solution (no embedded problem), its file gone, its hash that of another file
    bare = dataclasses.replace(sol, problem_data=None, problem="lab_1")
    with pytest.raises(InputError, match="cannot be found"):
        api.solution_problem(bare)
    # the built-in itself, with its own hash, is found
    lab = api.load("lab_1")
    from ftamp.solution import file_sha256

    ok = dataclasses.replace(bare, problem_file=None, problem_sha256=file_sha256(lab.source))
    assert api.solution_problem(ok) == lab
