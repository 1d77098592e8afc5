"""``settings.placement``: stable by default for a new problem file; every built-in benchmark (the
files and the generated families) declares the thesis' ``centre`` explicitly; bad values name the
field and the value."""

from __future__ import annotations

import pytest
import yaml

from ftamp.benchmarks import PROBLEM_DIR, builtin_problems, problem_path
from ftamp.benchmarks.generators import scalability_names, scalability_problem, write_family
from ftamp.errors import ProblemFileError
from ftamp.pntc.from_problem import world_from_problem
from ftamp.scene import Settings, dumps_problem, load_problem, problem_from_text
from ftamp.scene.problem import PLACEMENTS

NEW = """
name: fresh
robots: [{name: Q}]
surfaces: [{name: table, size: [1.0, 1.0, 0.1], pose: [0.5, 0.0, 0.55]}]
objects:
  - {name: A, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [0.0, 0.1]}}
  - {name: B, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [0.0, -0.1]}}
goal: {parents: {B: A}}
"""


def test_a_new_file_without_the_setting_is_stable():
    p = problem_from_text(NEW)
    assert p.settings.placement == "stable" and PLACEMENTS[0] == "stable"
    assert p.settings.stability_margin == pytest.approx(0.005)
    w = world_from_problem(p)
    assert w.placement == "stable" and w.stability_margin == pytest.approx(0.005)
    assert Settings().placement == "stable"


@pytest.mark.parametrize("name", builtin_problems())
def test_every_builtin_file_declares_centre(name):
    with open(problem_path(name), encoding="utf-8") as fh:
        raw = yaml.safe_load(fh)
    assert (raw.get("settings") or {}).get("placement") == "centre", name
    assert load_problem(problem_path(name)).settings.placement == "centre"


def test_every_generated_family_member_declares_centre(tmp_path):
    for name in scalability_names():
        assert scalability_problem(name).settings.placement == "centre", name
    for path in write_family(tmp_path)[:2]:
        assert load_problem(path).settings.placement == "centre"
        assert yaml.safe_load(path.read_text())["settings"]["placement"] == "centre"
    assert PROBLEM_DIR.is_dir()


def test_the_setting_round_trips():
    for placement in PLACEMENTS:
        p = problem_from_text(NEW + f"settings: {{placement: {placement}, stability_margin: 0.002}}\n")
        assert p.settings.placement == placement
        q = problem_from_text(dumps_problem(p))
        assert q.settings.placement == placement
        assert q == p and q.settings.stability_margin == pytest.approx(0.002)


@pytest.mark.parametrize("settings,field,value", [
    ("{placement: topple}", "settings.placement", "topple"),
    ("{placement: Centre}", "settings.placement", "Centre"),
    ("{placement: 1}", "settings.placement", 1),
    ("{stability_margin: -0.001}", "settings.stability_margin", -0.001),
    ("{stability_margin: wide}", "settings.stability_margin", "wide"),
    ("{placment: centre}", "settings.placment", "placment"),
])
def test_bad_settings_name_the_field_and_value(settings, field, value):
    with pytest.raises(ProblemFileError) as e:
        problem_from_text(NEW + f"settings: {settings}\n")
    assert e.value.field == field and e.value.value == value
    if field == "settings.placement":
        assert "stable" in str(e.value) and "centre" in str(e.value)
