"""Typed solver options: every registered solver refuses an unknown key or a wrong type, naming
the key and the solver, before anything is solved; variants are defaults, never overrides."""

from __future__ import annotations

import dataclasses

import pytest

from ftamp.cli import EXIT_BAD_INPUT, main
from ftamp.errors import InputError
from ftamp.solvers import SOLVERS, SolverConfig, SolverOptions, get_solver
from ftamp.solvers.options import DiverseOptions, FNPPOptions, PlanningOptions


@pytest.mark.parametrize("name", list(SOLVERS))
def test_every_solver_has_typed_options(name):
    solver = get_solver(name)
    opts = solver.options(SolverConfig())
    assert isinstance(opts, SolverOptions) and dataclasses.is_dataclass(opts)
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field"):
        opts.trajectory_attempts = 5
    with pytest.raises(InputError, match=rf"unknown option for solver {name} \(its options: ") as e:
        solver.options(SolverConfig(options={"no_such_option": 1}))
    assert e.value.field == "options.no_such_option"
    with pytest.raises(InputError, match=rf"trajectory_attempts .* must be an integer.*\(solver {name}\)"):
        solver.options(SolverConfig(options={"trajectory_attempts": "two"}))
    # every field can be set by name, with its own default (a round trip)
    same = solver.options(SolverConfig(options={k: getattr(opts, k) for k in opts.names()}))
    assert same == opts


def test_values_given_by_name_are_converted_only_where_unambiguous():
    o = PlanningOptions().parse({"planner_primary_limit": 3, "planner_fallback": "None"}, solver="x")
    assert o.planner_primary_limit == 3.0 and isinstance(o.planner_primary_limit, float)
    assert o.planner_fallback is None
    for bad in ({"planner_skip_after": 1.5}, {"planner_skip_after": True},
                {"planner_primary_limit": float("inf")}, {"planner_search": 3}):
        with pytest.raises(InputError, match=r"\(solver x\)"):
            PlanningOptions().parse(bad, solver="x")
    with pytest.raises(InputError, match="solver fnpp_trng takes FNPPOptions, not DiverseOptions"):
        get_solver("fnpp_trng").options(SolverConfig(options=DiverseOptions()))
    typed = FNPPOptions(soft_conflicts=2)
    assert get_solver("fnpp_trng").options(SolverConfig(options=typed)) is typed


def test_variants_are_defaults_the_user_can_change():
    """The Diverse variants plan with their own search and fallback by default, and an option
    given by the user is kept (they no longer override planner_fallback / planner_skip_after)."""
    d = get_solver("diverse_n4_meta").options(SolverConfig())
    assert (d.planner_search, d.planner_fallback, d.planner_skip_after) == \
        ("wastar-ff", "lazy-wastar-ff", 0)
    d = get_solver("diverse_n4_meta").options(SolverConfig(options={
        "planner_fallback": "lazy-wastar2-ff>lazy-wastar-ff", "planner_skip_after": 3}))
    assert d.planner_fallback == "lazy-wastar2-ff>lazy-wastar-ff" and d.planner_skip_after == 3
    assert d.n_plans == 4 and d.extraction == "meta"
    t = get_solver("fnpp_t").options(SolverConfig(options={"graph_database": True}))
    assert t.extraction.graph_database and not t.extraction.relaxations


def test_cli_refuses_a_bad_option_before_solving(capsys, fd_searches, tmp_path):
    out = tmp_path / "o"
    code = main(["solve", "pick_place", "--quiet", "--out", str(out), "--solver", "one_way",
                 "--option", "soft_conflicts=2"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "options.soft_conflicts" in err and "one_way" in err
    assert not fd_searches and not out.exists()
    code = main(["solve", "pick_place", "--quiet", "--option", "n_plans=many",
                 "--solver", "diverse_n4_meta"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "n_plans" in err and "diverse_n4_meta" in err
    code = main(["bench", "--problems", "pick_place", "--solvers", "fnpp_trng,mbts", "--seeds", "1",
                 "--store", str(tmp_path / "s.jsonl"), "--option", "soft_conflicts=1"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "solver mbts" in err and not (tmp_path / "s.jsonl").exists()


@pytest.mark.parametrize("name", list(SOLVERS))
def test_every_option_has_a_one_line_doc(name):
    from ftamp.solvers.options import describe_options

    rows = describe_options(get_solver(name).options())
    assert rows and all(doc for _, _, doc in rows), [n for n, _, d in rows if not d]


def test_cli_lists_a_solvers_options_with_its_defaults(capsys):
    assert main(["list", "--solver", "diverse_n4_meta"]) == 0
    out = capsys.readouterr().out
    assert "n_plans = 4" in out and "extraction = meta" in out
    assert "planner_fallback = lazy-wastar-ff" in out and "pose_bound = none" in out
    assert main(["list", "--solver", "nope"]) == EXIT_BAD_INPUT
