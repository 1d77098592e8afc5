"""The validator's own stability check (ftamp.validate.stability): the worst margin of any stack
in every report, a violation only where the problem asks for ``placement: stable``."""

import copy
from pathlib import Path

import numpy as np
import pytest

from ftamp import api
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import problem_from_text
from ftamp.solution import pose7_to_matrix
from ftamp.validate import validate_solution
from ftamp.validate.stability import stack_margins

TOWER = (Path(__file__).resolve().parents[1] / "data" / "tower3.yaml").read_text()
PLAN = ["pick A Q A_init", "place A Q pad", "pick B Q B_init", "place B Q A", "pick C Q C_init",
        "place C Q B"]


def _problem(placement=None):
    return problem_from_text(TOWER if placement is None
                             else TOWER + f"settings: {{placement: {placement}}}\n")


@pytest.fixture(scope="module")
def stable_solution():
    p = _problem()
    assert p.settings.placement == "stable"
    sol = api.solve(p, trajectory=False, time_limit=60)
    assert sol.status == "solved"
    return p, sol


def test_the_stable_solvers_tower_is_stable_by_the_validators_check(stable_solution):
    p, sol = stable_solution
    r = validate_solution(domain_from_problem(p), sol)
    assert r.ok, r
    assert r.metrics["min_stability_margin"] >= p.settings.stability_margin - 1e-4
    assert r.checked["stacks"] > 0
    d = domain_from_problem(p)
    final = [m for m in stack_margins(d.world, sol.states, [
        {x: pose7_to_matrix(v) for x, v in kf["objects"].items()} for kf in sol.keyframes])
        if m.step == len(sol.keyframes) - 1]
    assert {m.members for m in final} >= {("A", "B", "C"), ("B", "C"), ("C",)}


def _lean(sol, shift=0.024):
    """The final tower leaning: B 2.4 cm along A's x, C 2.4 cm further along — every centre
    over the block below (what ``centre`` asks), the centre of mass of B and C 3.6 cm out on A's
    2.5 cm half side."""
    out = copy.deepcopy(sol)
    kf = out.keyframes[-1]["objects"]
    TA = pose7_to_matrix(kf["A"])
    for x, i in (("B", 1), ("C", 2)):
        kf[x] = list(np.concatenate([TA[:3, 3] + TA[:3, :3] @ np.array([i * shift, 0.0, 0.05 * i]),
                                     np.asarray(kf["A"][3:], float)]))
    return out


def test_a_leaning_centre_tower_is_reported_unstable(stable_solution):
    """Built with ``centre`` placement (each centre over its direct support), the leaning tower
    passes the placement checks, has a negative stability metric, and is a violation only
    under ``stable``."""
    _, sol = stable_solution
    lean = _lean(sol)
    last = len(lean.keyframes) - 1
    r = validate_solution(domain_from_problem(_problem("centre")), lean)
    assert r.metrics["min_stability_margin"] == pytest.approx(0.025 - 0.036, abs=1e-4)
    assert r.metrics["min_stability_at"] == f"step {last}: B,C on A"
    assert not r.of_kind("stability")
    assert not [v for v in r.of_kind("placement") if v.step == last]
    r = validate_solution(domain_from_problem(_problem("stable")), lean)
    # B and C on A topple (the whole tower on the pad may too, depending on where the solve
    # put A on the pad)
    (v,) = [v for v in r.of_kind("stability") if v.entities == ("B", "C", "A")]
    assert v.step == last
    assert v.magnitude == pytest.approx(0.011 - 1e-3, abs=1e-4)
    assert "topples" in v.message and not r.ok


def test_centre_solutions_carry_the_metric():
    """Every report has the metric, whatever the placement model (here a centre solve)."""
    sol = api.solve(_problem("centre"), plan=PLAN, trajectory=False)
    r = validate_solution(domain_from_problem(_problem("centre")), sol)
    assert isinstance(r.metrics["min_stability_margin"], float)
    assert not r.of_kind("stability")
