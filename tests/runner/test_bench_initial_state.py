"""ftamp bench refuses a problem whose initial state is infeasible before any job runs."""

from __future__ import annotations

from ftamp.benchmarks import problem_path
from ftamp.cli import EXIT_BAD_INPUT, main


def test_bench_refuses_an_infeasible_initial_state_before_running(tmp_path, capsys):
    text = problem_path("pick_place").read_text()
    bad = tmp_path / "overlap.yaml"
    # a second block C 5 mm beside B: closer than the 1 cm collision margin
    extra = ("  - name: C\n    kind: block\n    size: [0.06, 0.15, 0.09]\n"
             "    init_parent: table\n    init_pose: {at: [-0.235, 0.1], yaw_deg: 0}\n")
    assert "\ngoal:" in text
    bad.write_text(text.replace("\ngoal:", "\n" + extra + "goal:", 1))
    store = tmp_path / "s.jsonl"
    code = main(["bench", "--problems", str(bad), "--solvers", "fnpp_trng", "--seeds", "1",
                 "--store", str(store), "-q"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "'B'" in err and "'C'" in err and "margin" in err
    assert not store.exists()
