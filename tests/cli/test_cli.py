"""The ``ftamp`` command line: subcommands, outputs, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ftamp import api
from ftamp.benchmarks import problem_path
from ftamp.cli import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_SOLVED, main

PLAN = "pick B Q B_init;place B Q red_table"


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """``ftamp solve pick_place --out DIR --json`` run once for several tests."""
    out = tmp_path_factory.mktemp("cli") / "run"
    import contextlib
    import io

    so, se = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        code = main(["solve", "pick_place", "--out", str(out), "--json", "--seed", "0"])
    return code, so.getvalue(), se.getvalue(), out


def test_list_names_problems_and_solvers(capsys):
    code, out, _ = _run(capsys, "list")
    assert code == 0
    assert "pick_place" in out and "single_plan" in out
    lines = [ln for ln in out.splitlines() if ln.strip().startswith("pick_place")]
    assert len(lines) == 1 and len(lines[0].split()) > 2        # with a description


def test_solve_json_and_output_folder(solved):
    code, out, err, folder = solved
    assert code == EXIT_SOLVED, err
    objs = [ln for ln in out.splitlines() if ln.strip()]
    assert len(objs) == 1
    obj = json.loads(objs[0])
    for k in ("status", "plan", "plan_length", "time_s", "nlp_count", "validated", "seed",
              "solver", "problem"):
        assert k in obj
    assert obj["status"] == "solved" and obj["problem"] == "pick_place" and obj["seed"] == 0
    assert obj["plan_length"] == len(obj["plan"]) > 0 and obj["nlp_count"] >= 1
    assert obj["solver"] == api.default_solver()
    assert obj["validated"] in (True, None)
    assert obj["validated"] is (True if api.validator_available() else None)
    names = {p.name for p in folder.iterdir()}
    assert {"solution.json", "summary.txt", "viewer.html"} <= names
    pngs = sorted(n for n in names if n.endswith(".png"))
    sol = api.load_solution(folder / "solution.json")
    assert sol.plan == obj["plan"] and len(sol.keyframes) == len(obj["plan"]) + 1
    summary = (folder / "summary.txt").read_text()
    assert "solved" in summary and obj["plan"][0] in summary
    if "not rendered" not in summary:
        assert len(pngs) == len(sol.keyframes)
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".")]   # no temp left


def test_show_writes_viewer_and_prints_path(solved, capsys, tmp_path):
    folder = solved[3]
    target = tmp_path / "v.html"
    code, out, _ = _run(capsys, "show", str(folder / "solution.json"), "--out", str(target))
    assert code == 0 and out.strip() == str(target) and target.is_file()
    assert "MeshCat.Viewer" in target.read_text()


def test_validate(solved, capsys, tmp_path):
    folder = solved[3]
    code, out, err = _run(capsys, "validate", str(folder / "solution.json"))
    if not api.validator_available():
        assert code == EXIT_FAILED and "not available" in err
        pytest.skip("ftamp.validate is not available")
    assert code == 0, out + err
    # a tampered solution: the robot no longer reaches the block at the pick keyframe
    d = json.loads((folder / "solution.json").read_text())
    d["keyframes"][1]["robots"]["Q"] = d["keyframes"][0]["robots"]["Q"]
    d["trajectories"] = []
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    code, out, _ = _run(capsys, "validate", str(bad), "--problem", "pick_place")
    assert code == EXIT_FAILED and "INVALID" in out


def _malformed(tmp_path: Path) -> Path:
    text = problem_path("pick_place").read_text()
    assert "size: [0.06, 0.15, 0.09]" in text
    p = tmp_path / "broken.yaml"
    p.write_text(text.replace("size: [0.06, 0.15, 0.09]", "size: [0.06, -0.15, banana]"))
    return p


def test_malformed_problem_exits_2_and_writes_nothing(capsys, tmp_path):
    bad = _malformed(tmp_path)
    out = tmp_path / "never"
    code, so, err = _run(capsys, "solve", str(bad), "--out", str(out), "--json")
    assert code == EXIT_BAD_INPUT
    assert so == ""
    assert "broken.yaml" in err and "size" in err
    assert "Traceback" not in err
    assert not out.exists()


def test_unknown_solver_and_problem_exit_2(capsys, tmp_path):
    out = tmp_path / "never"
    code, _, err = _run(capsys, "solve", "pick_place", "--solver", "no_such_solver", "--out",
                        str(out))
    assert code == EXIT_BAD_INPUT and "no_such_solver" in err and not out.exists()
    code, _, err = _run(capsys, "solve", "no_such_problem")
    assert code == EXIT_BAD_INPUT and "no_such_problem" in err
    code, _, err = _run(capsys, "solve", "pick_place", "--seed", "x")
    assert code == EXIT_BAD_INPUT and "Traceback" not in err
    code, _, err = _run(capsys, "graph", "pick_place", "--plan", "fly B Q")
    assert code == EXIT_BAD_INPUT and "fly B Q" in err


def test_no_trajectory_does_less_work(capsys):
    code, out, _ = _run(capsys, "solve", "pick_place", "--solver", "single_plan",
                        "--no-trajectory", "--json", "--quiet")
    assert code == 0
    fast = json.loads(out)
    code, out, _ = _run(capsys, "solve", "pick_place", "--solver", "single_plan", "--json",
                        "--quiet")
    full = json.loads(out)
    assert fast["status"] == full["status"] == "solved"
    assert fast["nlp_count"] < full["nlp_count"]     # the trajectory NLP is skipped


def test_quiet_prints_nothing_and_plain_log_lines_otherwise(capsys):
    code, out, err = _run(capsys, "solve", "pick_place", "--solver", "single_plan",
                          "--no-trajectory", "--quiet")
    assert code == 0 and out == "" and err == ""
    code, out, err = _run(capsys, "solve", "pick_place", "--solver", "single_plan",
                          "--no-trajectory")
    assert code == 0 and "status:     solved" in out
    assert "\r" not in err and err.count("\n") >= 1 and err.startswith("ftamp:")


def test_graph_writes_a_picture(capsys, tmp_path):
    target = tmp_path / "g.png"
    code, out, _ = _run(capsys, "graph", "pick_place", "--plan", PLAN, "--out", str(target))
    assert code == 0 and out.strip() == str(target)
    assert target.is_file() and target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = tmp_path / "t.svg"
    code, _, _ = _run(capsys, "graph", "pick_place", "--plan", PLAN, "--trajectories",
                      "--hide", "Collision", "--out", str(svg))
    assert code == 0 and "<svg" in svg.read_text()


# what `ftamp graph` drew, read back from its SVG: matplotlib writes every patch as a
# <g id="patch_N"> with one <path> (a factor square: straight lines only; a variable circle:
# Bezier curves, "C") whose style names its fill, and every text as a comment before its glyphs
_SVG = "{http://www.w3.org/2000/svg}"
_WAYPOINT_FILL = "#eeeeee"          # graph_draw's face of trajectory variables


def _drawn(path: Path):
    """(factor squares by fill colour, variable circles by fill colour, text labels)."""
    import re
    import xml.etree.ElementTree as ET
    from collections import Counter

    text = path.read_text()
    squares: Counter = Counter()
    circles: Counter = Counter()
    for g in ET.fromstring(text).iter(f"{_SVG}g"):
        if not g.get("id", "").startswith("patch_"):
            continue
        style = g.find(f"{_SVG}path").get("style", "")
        if "stroke" not in style:   # the figure's background
            continue
        fill = re.search(r"fill: (#[0-9a-f]{6})", style).group(1)
        (circles if "C" in g.find(f"{_SVG}path").get("d") else squares)[fill] += 1
    return squares, circles, Counter(re.findall(r"<!-- (.*?) -->", text))


def _graph_nlp(trajectories: bool, waypoints: int = 5):
    """The factored NLP `ftamp graph pick_place --plan PLAN` draws, built directly."""
    from ftamp.pntc.builder import BuildOptions, build_graph
    from ftamp.viz.viewer import as_domain

    opts = BuildOptions(trajectories=trajectories, waypoints=waypoints)
    return build_graph(as_domain(api.load("pick_place")), PLAN.split(";"), opts).nlp


def _draw(capsys, out: Path, *options):
    code, stdout, err = _run(capsys, "graph", "pick_place", "--plan", PLAN, *options,
                             "--out", str(out))
    assert code == 0 and stdout.strip() == str(out), err
    return _drawn(out)


def test_graph_hide_leaves_a_factor_type_out(capsys, tmp_path):
    from collections import Counter

    from ftamp.viz.graph_draw import COLLISION_COLOR

    nlp = _graph_nlp(trajectories=False)
    types = Counter(f.ftype for f in nlp.factors)
    others = {t: n for t, n in types.items() if t != "Collision"}
    assert types["Collision"] > 0 and {"Kin", "Ref", "Grasp"} <= set(others)

    sq, ci, lab = _draw(capsys, tmp_path / "plain.svg")
    assert sq[COLLISION_COLOR] > 0                            # collision factors drawn brown
    assert {t: lab[t] for t in others} == others              # every other one, labelled
    assert sum(ci.values()) == len(nlp.variables)

    sq_h, ci_h, lab_h = _draw(capsys, tmp_path / "hidden.svg", "--hide", "Collision")
    assert sq_h[COLLISION_COLOR] == 0
    assert not any(t.startswith("×") for t in lab_h)          # nor grouped ones
    assert sum(sq_h.values()) == sum(others.values()) < sum(sq.values())
    assert {t: lab_h[t] for t in others} == others            # the others all stay
    assert ci_h == ci                                         # and so do the variables

    # repeatable: two types out, collisions untouched
    sq_2, _, lab_2 = _draw(capsys, tmp_path / "two.svg", "--hide", "Kin", "--hide", "Ref")
    assert lab_2["Kin"] == lab_2["Ref"] == 0 and lab_2["Grasp"] == types["Grasp"]
    assert sq_2[COLLISION_COLOR] == sq[COLLISION_COLOR]
    assert sum(sq_2.values()) == sum(sq.values()) - types["Kin"] - types["Ref"]


def test_graph_trajectories_adds_trajectory_variables_and_factors(capsys, tmp_path):
    from collections import Counter

    from ftamp.viz.graph_draw import BOUNDARY_COLOR, COLLISION_COLOR

    keyframes, full, few = (_graph_nlp(False), _graph_nlp(True, 5), _graph_nlp(True, 3))
    n_wp = {name: sum(v.vtype == "trajectory" for v in g.variables)
            for name, g in (("keyframes", keyframes), ("full", full), ("few", few))}
    assert n_wp["keyframes"] == 0 < n_wp["few"] < n_wp["full"]
    n_boundary = Counter(f.ftype for f in full.factors)["Boundary"]
    assert n_boundary > 0

    sq, ci, lab = _draw(capsys, tmp_path / "default.svg")
    assert ci[_WAYPOINT_FILL] == 0 and sq[BOUNDARY_COLOR] == 0 and lab["Boundary"] == 0
    assert sum(ci.values()) == len(keyframes.variables)

    sq_t, ci_t, lab_t = _draw(capsys, tmp_path / "traj.svg", "--trajectories")
    assert ci_t[_WAYPOINT_FILL] == n_wp["full"]                # one small circle per waypoint
    assert sum(ci_t.values()) == len(full.variables)
    assert sq_t[BOUNDARY_COLOR] == lab_t["Boundary"] == n_boundary
    assert sum(sq_t.values()) > sum(sq.values())
    assert all(lab_t[v.key] == 1 for v in keyframes.variables)  # the keyframes stay

    _, ci_w, _ = _draw(capsys, tmp_path / "few.svg", "--trajectories", "--waypoints", "3")
    assert ci_w[_WAYPOINT_FILL] == n_wp["few"]

    sq_th, ci_th, _ = _draw(capsys, tmp_path / "traj_hidden.svg", "--trajectories",
                            "--hide", "Collision")
    assert sq_th[COLLISION_COLOR] == 0 and ci_th == ci_t
    assert sq_th[BOUNDARY_COLOR] == n_boundary


def test_console_script_help_documents_exit_codes():
    exe = Path(sys.executable).with_name("ftamp")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "ftamp.cli"]
    p = subprocess.run(cmd + ["--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0
    for c in ("0 ", "1 ", "2 ", "3 ", "130"):
        assert c in p.stdout
    assert "exit codes" in p.stdout
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert p.returncode == 2


def test_api_outputs_are_atomic(tmp_path, monkeypatch):
    import ftamp.viz.viewer as viewer

    prob = api.load("pick_place")
    sol = api.solve(prob, solver="single_plan", trajectory=False)
    assert sol.solved and sol.problem_file and sol.problem_sha256
    snaps = api.snapshots(prob, sol)
    assert len(snaps) == len(sol.keyframes) and "pick" in snaps[1].label

    def boom(*a, **k):
        raise RuntimeError("disk full")

    monkeypatch.setattr(viewer, "write_viewer", boom)
    out = tmp_path / "o"
    # a failed optional output keeps the solution: solution.json and summary.txt are written,
    # the viewer is missing and named, and no temporary folder is left
    with pytest.raises(api.OutputError, match=r"viewer.*disk full") as e:
        api.write_outputs(prob, sol, out)
    assert e.value.solution == sol
    assert [p.name for p in tmp_path.iterdir()] == ["o"]
    assert (out / "solution.json").is_file() and (out / "summary.txt").is_file()
    assert not (out / "viewer.html").exists()
    monkeypatch.undo()
    import shutil

    shutil.rmtree(out)
    out.mkdir()
    (out / "old.txt").write_text("x")
    api.write_outputs(prob, sol, out, validated=None)  # an existing folder is replaced whole
    assert (out / "solution.json").is_file() and not (out / "old.txt").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["o"]


def test_solve_option_reaches_the_solver(capsys, fd_searches):
    """``ftamp solve --option KEY=VALUE`` sets a solver option, as ``ftamp bench --option``."""
    code, out, _ = _run(capsys, "solve", "pick_place", "--no-trajectory", "--json", "--quiet",
                        "--option", "planner_search=lazy-wastar-ff")
    assert code == 0 and json.loads(out)["status"] == "solved"
    assert fd_searches and set(fd_searches) == {"lazy-wastar-ff"}
    code, out, err = _run(capsys, "solve", "pick_place", "--option", "soft_conflicts")
    assert code == EXIT_BAD_INPUT and out == "" and "--option" in err and "soft_conflicts" in err


def test_solve_refuses_an_unknown_planner_search_before_solving(capsys, fd_searches, tmp_path):
    out_dir = tmp_path / "o"
    code, out, err = _run(capsys, "solve", "pick_place", "--out", str(out_dir),
                          "--option", "planner_fallback=lazy-wastar2-ff>fastest")
    assert code == EXIT_BAD_INPUT and out == "" and not fd_searches and not out_dir.exists()
    assert "options.planner_fallback" in err and "fastest" in err and "lazy-wastar2-ff" in err
    code, out, err = _run(capsys, "solve", "pick_place", "--option", "planner_skip_after=-1")
    assert code == EXIT_BAD_INPUT and "planner_skip_after" in err and not fd_searches


def test_bench_takes_generated_family_names(capsys, tmp_path):
    store = tmp_path / "s.jsonl"
    code, out, err = _run(capsys, "bench", "--problems", "tower_4", "--solvers", "fnpp_trng",
                          "--seeds", "1", "--no-trajectory", "--workers", "1", "--store",
                          str(store), "-q")
    assert code == 0, err
    assert json.loads(store.read_text().splitlines()[0])["result"]["problem"] == "tower_4"
    code, out, err = _run(capsys, "bench", "--problems", "tower_5", "--store", str(store))
    assert code == EXIT_BAD_INPUT and "tower_5" in err and "cluttered_6" in err
