"""ftamp sample / api.sample: many diverse keyframe solutions of one plan, each validated;
bad input is exit 2, nothing written."""

from __future__ import annotations

import json

import numpy as np

from ftamp import api
from ftamp.cli import EXIT_BAD_INPUT, EXIT_SOLVED, main

PLAN = "pick B Q B_init;place B Q red_table"


def test_sample_writes_validated_diverse_solutions(tmp_path, capsys):
    out = tmp_path / "s"
    code = main(["sample", "pick_place", "--plan", PLAN, "--n", "3", "--time-limit", "30",
                 "--json", "--out", str(out)])
    obj = json.loads(capsys.readouterr().out)
    assert code == EXIT_SOLVED and obj["status"] == "sampled"
    assert obj["n_samples"] == 3 == obj["validated"] and obj["samples_per_s"] > 0
    files = sorted(out.glob("sample_*.json"))
    assert len(files) == 3 and (out / "viewer_000.html").is_file()
    sols = [api.load_solution(f) for f in files]
    assert all(api.validate(api.solution_problem(s), s).ok for s in sols)
    # diverse: the grasps differ between samples
    qs = [np.asarray(s.robot_q(1, "Q")) for s in sols]
    assert min(np.linalg.norm(a - b) for i, a in enumerate(qs) for b in qs[i + 1:]) > 1e-3


def test_same_seed_same_samples():
    a = api.sample("pick_place", PLAN, n=2, time_limit=30, seed=1)
    b = api.sample("pick_place", PLAN, n=2, time_limit=30, seed=1)
    assert [s.keyframes for s in a.solutions] == [s.keyframes for s in b.solutions]


def test_bad_input_is_exit_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "s"
    for argv, needle in ((["--n", "0"], "field 'n'"), (["--time-limit", "-1"], "time_limit"),
                         (["--plan", "place B Q red_table"], "plan[0]")):
        code = main(["sample", "pick_place", "--out", str(out), *argv])
        err = capsys.readouterr().err
        assert code == EXIT_BAD_INPUT and needle in err, err
        assert not out.exists()
