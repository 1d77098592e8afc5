"""bench/sampling.py with the outside sampler beside a baseline, and
bench/sampling_keyframes.py with and without the keyframe sampler: both run end to end on
pick_place and report what they measured."""

import importlib.util
from pathlib import Path

import pytest

from ftamp.nlp.peers import available_peers

BENCH = Path(__file__).resolve().parents[2] / "bench"
PLAN = "pick B Q B_init;place B Q red_table"


def _load(name):
    spec = importlib.util.spec_from_file_location(f"{name}_bench", BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.skipif(available_peers()["rai"] is not None, reason=str(available_peers()["rai"]))
def test_sampling_bench_puts_optsam_beside_expert1(capsys):
    bench = _load("sampling")
    assert bench.main(["--problem", "pick_place", "--plan", PLAN, "--budget", "2",
                       "--methods", "expert1,optsam"]) == 0
    out = capsys.readouterr().out
    rows = [ln for ln in out.splitlines() if ln.startswith("| Expert 1") or ln.startswith("| optsam")]
    assert len(rows) == 2, out
    assert "≤ 600 evaluations per operation" in out


def test_keyframes_bench_compares_both_settings(tmp_path, capsys):
    from ftamp import api

    f = tmp_path / "pp.warm.json"
    api.sample("pick_place", PLAN, n=2, time_limit=30).tree.save(f)
    bench = _load("sampling_keyframes")
    assert bench.main(["--warm-start", str(f), "--problems", "pick_place", "--solvers",
                       "meta_opt", "--seeds", "1"]) == 0
    out = capsys.readouterr().out
    rows = [ln for ln in out.splitlines() if ln.startswith("| meta_opt")]
    assert len(rows) == 2, out
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows]
    assert cells[0][2] == cells[1][2] == "1 / 1"            # solved and validated
    assert cells[0][-1] == "–" and cells[1][-1] == "1 / 1"  # the sampler asked and answered
