"""The benchmark harness' job keys, summaries and tables (synthetic records: nothing is solved)."""

from ftamp.benchmarks.harness import format_diverse_table, format_table, make_jobs, summarize


def _rec(problem, solver, seed, solved, t=1.0, nlps=10, length=3, status="ok", **extra):
    res = {"problem": problem, "solver": solver, "seed": seed, "solved": solved, "time_s": t,
           "nlp_count": nlps, "plan_length": length if solved else 0, **extra}
    return {"key": f"{problem}/{solver}/seed={seed}",
            "kwargs": {"problem": problem, "solver": solver, "seed": seed},
            "status": status, "result": res if status == "ok" else None}


def test_job_keys_are_unique_and_options_change_them():
    jobs = make_jobs(["lab_1", "lab_2"], ["fnpp_trng", "mbts"], range(3), 10.0)
    keys = [j.key for j in jobs]
    assert len(keys) == len(set(keys)) == 12
    opt = make_jobs(["lab_1"], ["fnpp_trng"], [0], 10.0, options={"soft_conflicts": 2})
    assert opt[0].key not in keys and "soft_conflicts=2" in opt[0].key


def test_summary_counts_only_solved_runs_in_the_means():
    recs = [_rec("lab_1", "fnpp_trng", 0, True, 2.0, 20),
            _rec("lab_1", "fnpp_trng", 1, True, 4.0, 40),
            _rec("lab_1", "fnpp_trng", 2, False, 100.0, 500),
            _rec("lab_1", "fnpp_trng", 3, False, status="error")]
    s = summarize(recs)[("lab_1", "fnpp_trng")]
    assert (s["runs"], s["solved"]) == (4, 2)
    assert s["time_mean"] == 3.0 and s["nlp_mean"] == 30 and s["time_std"] == 1.0
    table = format_table(summarize(recs + [_rec("lab_1", "mbts", 0, True, 9.0, 5)]),
                         ["fnpp_trng", "mbts"])
    row = [line for line in table.splitlines() if line.startswith("| lab_1")][0]
    assert "3.3 [28]" in row and "2/3" in row            # the thesis' FNPP_trng and N0/N
    assert "2/4, 3.0±1.0, 30±10" in row and "(×3.0)" in row
    assert "(×3.0) · thesis 4.1 [25]" in row              # the thesis' own MBTS cell


def test_table_gives_the_thesis_cell_of_each_ablation_variant():
    recs = [_rec("lab_4", "fnpp_trng", 0, True, 5.0, 90), _rec("lab_4", "fnpp_tr", 0, False),
            _rec("lab_4", "fnpp_trn", 0, True, 7.0, 95), _rec("tower_6", "fnpp_t", 0, True)]
    table = format_table(summarize(recs), ["fnpp_tr", "fnpp_trn", "fnpp_trng", "fnpp_t"])
    lab4 = [x for x in table.splitlines() if x.startswith("| lab_4")][0]
    cells = [c.strip() for c in lab4.split("|")]
    assert cells[4] == "0/1, –±–, –±– · thesis fails"      # the thesis' FNPP_tr fails on Lab_4 too
    assert cells[5].endswith("(×1.4) · thesis 6.5 [70]")
    assert "thesis" not in cells[6]                        # fnpp_trng: the thesis column
    tower = [x for x in table.splitlines() if x.startswith("| tower_6")][0]
    assert "thesis" not in tower.split("|", 4)[4]         # not a problem of the thesis' table


def test_diverse_table_stands_beside_the_thesis():
    recs = [_rec("hanoi_1", "diverse_n4_meta", 0, True, 6.0, 30, pose_nlp_calls=12,
                 keyframe_nlp_calls=3),
            _rec("hanoi_1", "fnpp_trng", 0, True, 2.0, 25),
            _rec("blocks_5", "diverse_n4_meta", 0, False)]
    table = format_diverse_table(recs, ["diverse_n4_meta", "fnpp_trng"])
    lines = table.splitlines()
    hanoi = [x for x in lines if x.startswith("| hanoi_1")][0]
    assert "13.8 [14.0/3.4]" in hanoi and "34.7 [34.0/6.0]" in hanoi
    assert "1/1, 6.0 [12.0/3.0]" in hanoi and "1/1, 2.0 [25 NLPs]" in hanoi
    blocks = [x for x in lines if x.startswith("| blocks_5")][0]
    assert "not in the thesis" in blocks and "0/1" in blocks


def test_the_thesis_table_agrees_with_its_summary_figures():
    from ftamp.benchmarks.thesis import BASELINES_SOLVE, FNPP_TRNG, TABLE_5, table_5

    assert set(TABLE_5) == set(FNPP_TRNG)
    for p in TABLE_5:
        assert table_5(p, "fnpp_trng")[0] == FNPP_TRNG[p][0]
        assert (table_5(p, "mbts") is not None) == (table_5(p, "one_way") is not None) \
            == (p in BASELINES_SOLVE)
    assert round(sum(table_5(p, "fnpp_trng")[0] for p in TABLE_5), 1) == 295.5
