"""The meta-solver's table (thesis ch. 7) from benchmark records: normalised by the best
median of the three policies, beside the thesis' numbers, and printed by ``ftamp bench`` when
every problem is one of the seven meta problems."""

from __future__ import annotations

from ftamp.benchmarks.meta_table import format_meta_table


def _rec(problem, solver, seed, nlp_time, solved=True):
    res = {"solved": solved, "nlp_time": nlp_time, "nlp_count": int(nlp_time * 10),
           "time_s": nlp_time + 0.5, "status": "solved" if solved else "timeout"}
    return {"key": f"{problem}/{solver}/{seed}", "status": "ok",
            "kwargs": {"problem": problem, "solver": solver, "seed": seed}, "result": res}


RECS = ([_rec("meta_small", "meta", s, t) for s, t in enumerate([1.0, 2.0, 3.0])]
        + [_rec("meta_small", "meta_conflicts", s, t) for s, t in enumerate([2.0, 4.0, 6.0])]
        + [_rec("meta_stack", "meta", s, t) for s, t in enumerate([1.0, 1.0, 1.0])]
        + [_rec("meta_stack", "meta_conflicts", 0, 1.0), _rec("meta_stack", "meta_conflicts", 1, 0.5),
           _rec("meta_stack", "meta_conflicts", 2, 9.0, solved=False)])


def test_normalised_by_the_policies_best_median_beside_the_thesis():
    text = format_meta_table(RECS, ["meta_small", "meta_stack"], ["meta", "meta_conflicts"], 60.0)
    assert "3 seeds per cell, time limit 60 s, keyframes only" in text
    rows = [line for line in text.splitlines() if line.startswith("| 1 | small")]
    # Meta's median 2.0 is the reference: Q1/Q2/Q3 1.5/2/2.5 -> 0.8/1.0/1.2; MetaC twice that, marked worse than 1.5 x the best
    assert "**0.8** / **1.0** / **1.2**" in rows[0] and "1.5! / 2.0! / 2.5!" in rows[0]
    assert "0.7 / 1.0 / 2.3" in rows[0]          # the thesis' Opt on small
    stack = next(line for line in text.splitlines() if line.startswith("| 2 | stack"))
    assert "inf" in stack and "2/3" in stack      # an unsolved run counts as inf


def test_ftamp_bench_prints_it_for_the_meta_problems(monkeypatch, tmp_path, capsys):
    from ftamp.benchmarks import harness
    from ftamp.cli import main

    monkeypatch.setattr(harness, "run_benchmark", lambda *a, **k: RECS)
    out = tmp_path / "t.md"
    code = main(["bench", "--problems", "meta_small,meta_stack", "--solvers", "meta,meta_conflicts",
                 "--seeds", "3", "--time-limit", "60", "--no-trajectory", "--store",
                 str(tmp_path / "s.jsonl"), "--table", str(out), "-q"])
    printed = capsys.readouterr().out
    assert code == 1                      # one run of the records is not solved
    assert "thesis Meta" in printed and "MetaC Q1 / Q2 / Q3" in printed
    assert out.read_text().strip() == printed.strip()
