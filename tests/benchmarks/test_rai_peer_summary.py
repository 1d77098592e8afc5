"""bench/rai_peer.py's comparison lines: problems solved and validated per solver, and on the
problems both solve, our runs faster than rai's median."""

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location(
    "rai_peer_bench", Path(__file__).resolve().parents[2] / "bench" / "rai_peer.py")
rai_peer = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rai_peer)


def _r(p, s, solved, wall, status="solved"):
    return {"problem": p, "solver": s, "solved": solved, "wall_s": wall, "status": status,
            "motion": solved, "mem_mb": 100.0}


def test_summary_counts_problems_and_faster_runs():
    recs = [_r("a", "rai_lgp", True, 10.0), _r("a", "rai_lgp", True, 30.0),
            _r("a", "ours", True, 5.0), _r("a", "ours", True, 25.0),
            _r("b", "rai_lgp", False, 100.0, "no_plan"), _r("b", "ours", True, 1.0),
            {**_r("c", "rai_lgp", False, 0.0, "unsupported"), "unsupported": "push"}, _r("c", "ours", False, 100.0, "timeout")]
    by = {}
    for r in recs:
        by.setdefault((r["problem"], r["solver"]), []).append(r)
    lines = rai_peer.summary(by, ["a", "b", "c"], ["rai_lgp", "ours"])
    assert lines[0] == "* rai_lgp: solved and validated on 1 of 3 problems"
    # rai's median on a is 20 s: one of our two runs there is faster
    assert lines[1] == ("* ours: solved and validated on 2 of 3 problems; both solve 1, "
                        "its runs faster than rai's median on them: 1 of 2")
    text = rai_peer.table(recs, ["a", "b", "c"], ["rai_lgp", "ours"])
    assert "| c | unsupported: push |" in text and text.rstrip().endswith("1 of 2")
