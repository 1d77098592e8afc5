"""Fixtures shared by the tests."""

import pytest


@pytest.fixture
def fd_searches(monkeypatch):
    """The search string of every Fast Downward call the solvers make (through plan_once),
    in call order; the calls themselves run as usual."""
    import ftamp.solvers.planning as sp

    seen: list[str] = []
    real = sp.run_fast_downward

    def spy(task, config=None, **kw):
        seen.append(config.search)
        return real(task, config, **kw)

    monkeypatch.setattr(sp, "run_fast_downward", spy)
    return seen
