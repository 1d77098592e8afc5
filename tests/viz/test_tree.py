"""Computation trees of the meta-solvers (thesis ch. 7): the recorded tree matches the run's
counters and policy, survives the solution file, and is drawn in the thesis' legend (SVG); the
``ftamp tree`` command draws one run and checks its input."""

from __future__ import annotations

import dataclasses
import json
import xml.etree.ElementTree as ET

import pytest

from ftamp.cli import main
from ftamp.errors import InputError
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers import SolverConfig, get_solver
from ftamp.viz.tree import (DISCRETE_COLOR, FAILED_COLOR, FIXED_COLOR, FREE_COLOR,
                            FREE_GOAL_COLOR, GOAL_COLOR, NUMERIC_COLOR, draw_tree, layout_tree,
                            tree_of, tree_svg)

PROBLEM = "meta_occupied"
NAMES = ["meta", "meta_opt", "meta_sampling"]
SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def runs():
    from ftamp.benchmarks import named_problem
    from ftamp.pntc.from_problem import domain_from_problem

    dom = domain_from_problem(named_problem(PROBLEM))
    cfg = SolverConfig(trajectory=False, time_limit=30.0, seed=0)
    return {s: get_solver(s).solve(dom, cfg, problem_name=PROBLEM) for s in NAMES}, dom, cfg


@pytest.mark.parametrize("name", NAMES)
def test_tree_matches_the_counters(runs, name):
    sol = runs[0][name]
    assert sol.status == SolveStatus.SOLVED, sol.message
    st = sol.stats
    nodes = tree_of(sol)["nodes"]
    assert nodes[0]["edge"] == "root" and nodes[0]["parent"] is None
    assert [n["id"] for n in nodes] == list(range(len(nodes)))
    assert all(0 <= n["parent"] < n["id"] for n in nodes[1:])     # every edge's parent exists
    numeric = [n for n in nodes if n["edge"] == "numeric"]
    failed = [n for n in nodes if n["kind"] == "failed"]
    assert len(numeric) == st["numeric_expansions"]
    assert len(failed) == st["numeric_failures"] and all(n["edge"] == "numeric" for n in failed)
    assert len(nodes) - len(failed) == st["nodes"]
    discrete = [n for n in nodes if n["edge"] == "discrete"]
    assert len({n["parent"] for n in discrete}) == st["discrete_expansions"]
    assert sorted(n["expansion"] for n in numeric) == list(range(1, len(numeric) + 1))
    for n in nodes:
        assert n["free"] == n["depth"] - n["fixed"]
        assert (n["kind"] == "free") == (n["free"] > 0 and n["kind"] != "failed")
    # a numeric child fixes every step of its parent's prefix and keeps the parent's level then
    for n in numeric:
        p = nodes[n["parent"]]
        assert p["free"] > 0 and n["depth"] == p["depth"] and n["steps"] == [p["fixed"] + 1,
                                                                            p["depth"]]
        assert n["level"] >= p["level"]
        if n["kind"] != "failed":
            assert n["fixed"] == n["depth"]
    # the solution: one green node, at the discrete goal, and its path spells the plan
    sols = [n for n in nodes if n["solution"]]
    assert len(sols) == 1 and sols[0]["kind"] == "goal" and sols[0]["goal"]
    assert sols[0]["chosen"] >= 1
    path, i = [], sols[0]["id"]
    while nodes[i]["parent"] is not None:
        if nodes[i]["edge"] == "discrete":
            path.append(nodes[i]["action"])
        i = nodes[i]["parent"]
    assert path[::-1] == sol.plan


def test_each_policy_shapes_its_tree(runs):
    trees = {s: tree_of(runs[0][s])["nodes"] for s in NAMES}
    # Opt: numeric expansion only at nodes at the discrete goal (all keyframes jointly)
    opt = trees["meta_opt"]
    assert all(opt[n["parent"]]["goal"] and n["steps"][0] == 1
               for n in opt if n["edge"] == "numeric")
    # Sampling: never two consecutive free states (a discrete child's parent has none)
    smp = trees["meta_sampling"]
    assert all(smp[n["parent"]]["free"] == 0 for n in smp if n["edge"] == "discrete")
    assert all(n["steps"][0] == n["steps"][1] for n in smp if n["edge"] == "numeric")
    # Meta expands inner nodes numerically, and reinserts them: a level above 0 appears
    meta = trees["meta"]
    assert any(not meta[n["parent"]]["goal"] for n in meta if n["edge"] == "numeric")
    assert max(n["level"] for n in meta) >= 1


def test_recording_is_deterministic_and_survives_the_solution_file(runs, tmp_path):
    sols, dom, cfg = runs
    again = get_solver("meta_opt").solve(dom, cfg, problem_name=PROBLEM)
    assert again.stats["tree"] == sols["meta_opt"].stats["tree"]
    assert again.plan == sols["meta_opt"].plan
    path = sols["meta"].save(tmp_path / "solution.json")
    back = Solution.load(path)
    assert tree_of(back) == tree_of(sols["meta"])
    assert tree_svg(back) == tree_svg(sols["meta"])


def test_svg_parses_and_has_the_legend(runs, tmp_path):
    sol = runs[0]["meta"]
    nodes = tree_of(sol)["nodes"]
    res = draw_tree(sol, tmp_path / "t")
    assert res.svg == tmp_path / "t" / "tree.svg" and res.nodes == len(nodes)
    assert res.numeric == sol.stats["numeric_expansions"]
    assert res.failed == sol.stats["numeric_failures"]
    text = res.svg.read_text()
    root = ET.fromstring(text)
    assert root.tag == f"{SVG}svg"
    for colour in (FIXED_COLOR, GOAL_COLOR, FAILED_COLOR, FREE_COLOR, FREE_GOAL_COLOR,
                   DISCRETE_COLOR, NUMERIC_COLOR):
        assert colour in text
    texts = [t.text for t in root.iter(f"{SVG}text")]
    for legend in ("discrete expansion", "numeric expansion", "numeric expansion FAILED",
                   "free states"):
        assert legend in texts
    # one shape per node (squares for fixed/goal/failed, circles for free) besides the legend
    circles = root.findall(f"{SVG}circle")
    squares = [r for r in root.findall(f"{SVG}rect") if r.get("fill") in
               (FIXED_COLOR, GOAL_COLOR, FAILED_COLOR)]
    n_free = sum(1 for n in nodes if n["kind"] == "free")
    assert len(circles) == n_free + 2                      # + the two legend circles
    assert len(squares) == len(nodes) - n_free + 3         # + the three legend squares
    assert sum(1 for r in squares if r.get("fill") == GOAL_COLOR) == 1 + 1
    dashed = [ln for ln in root.findall(f"{SVG}line") if ln.get("stroke-dasharray")]
    assert len(dashed) == res.numeric + 1                  # numeric edges + the legend's
    for n in nodes:
        assert f"N{n['id']} · l={n['level']}" in texts
    assert any(t and t.startswith("place block1 W") for t in texts)
    if res.png is not None:
        assert res.png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_layout_is_top_down_without_overlap(runs):
    tree = tree_of(runs[0]["meta"])
    pos, w, h = layout_tree(tree)
    nodes = tree["nodes"]
    assert all(pos[n["id"]][1] > pos[n["parent"]][1] for n in nodes[1:])
    rows: dict[float, list[float]] = {}
    for x, y in pos.values():
        assert 0 <= x <= w and 0 <= y <= h
        rows.setdefault(y, []).append(x)
    for xs in rows.values():
        xs.sort()
        assert all(b - a >= 16.0 for a, b in zip(xs, xs[1:]))


def test_bad_trees_are_refused(runs):
    sol = runs[0]["meta"]
    with pytest.raises(InputError, match="no computation tree"):
        tree_of(dataclasses.replace(sol, stats={"nodes": 1}))
    tree = json.loads(json.dumps(sol.stats["tree"]))
    tree["nodes"][1]["parent"] = len(tree["nodes"])
    with pytest.raises(InputError, match="parent"):
        tree_of(tree)
    with pytest.raises(InputError, match="tree"):
        tree_of({"format": "something-else", "nodes": []})


def _cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_draws_a_run(capsys, tmp_path):
    out = tmp_path / "tree"
    code, so, _ = _cli(capsys, "tree", "meta_small", "--solver", "meta_opt", "--out", str(out),
                       "--json", "--time-limit", "30")
    assert code == 0
    rep = json.loads(so)
    assert rep["status"] == "solved" and rep["exit_code"] == 0
    sol = Solution.load(out / "solution.json")
    assert sol.solver == "meta_opt" and rep["numeric"] == sol.stats["numeric_expansions"]
    ET.fromstring((out / "tree.svg").read_text())


def test_cli_no_plan_still_draws_and_exits_1(capsys, tmp_path):
    out = tmp_path / "tree"
    code, so, _ = _cli(capsys, "tree", "meta_small", "--out", str(out), "--time-limit", "0.05",
                       "--json")
    assert code == 1
    rep = json.loads(so)
    assert rep["status"] in ("timeout", "no_plan") and rep["nodes"] >= 1
    assert ET.fromstring((out / "tree.svg").read_text()).tag == f"{SVG}svg"


@pytest.mark.parametrize("argv, named", [
    (["tree", "no_such_problem"], "no_such_problem"),
    (["tree", PROBLEM, "--solver", "no_such_solver"], "no_such_solver"),
    (["tree", PROBLEM, "--solver", "fnpp_trng"], "fnpp_trng"),
    (["tree", PROBLEM, "--time-limit", "-1"], "-1"),
])
def test_cli_bad_input_exits_2_naming_it(capsys, tmp_path, argv, named):
    out = tmp_path / "tree"
    code, _, err = _cli(capsys, *argv, "--out", str(out))
    assert code == 2
    assert named in err
    if "fnpp_trng" in argv:
        assert "only the meta-solvers record a computation tree" in err
    assert not out.exists()
