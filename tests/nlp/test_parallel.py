"""Independent components solved in forked workers: same result as one by one."""

import os

import numpy as np
import pytest

from ftamp.errors import InvalidValueError
from ftamp.nlp import ALConfig, AugmentedLagrangian, FactoredNLP, Ref, Variable, VarType
from ftamp.parallel import fork_available, fork_map

from tests.nlp.test_nlp_core import Circle, Dist

needs_fork = pytest.mark.skipif(not fork_available() or (os.cpu_count() or 1) < 2,
                                reason="needs fork and two cores")


def islands(n_islands=4, length=5):
    """``n_islands`` independent chains of points on circles, each fixed at one end."""
    nlp = FactoredNLP(name="islands")
    for j in range(n_islands):
        for i in range(length):
            nlp.add_variable(Variable(f"x{j}_{i}", 2, VarType.GENERIC, entity=f"p{j}", time=i,
                                      lower=-3, upper=3))
        nlp.add_factor(Ref(f"x{j}_0", [1.0 + j, 0.0]))
        for i in range(length - 1):
            nlp.add_factor(Dist(f"x{j}_{i}", f"x{j}_{i+1}", 0.4))
            nlp.add_factor(Circle(f"x{j}_{i+1}", 1.0 + j))
    return nlp


@needs_fork
def test_fork_map_runs_in_other_processes_and_keeps_the_order():
    parent = os.getpid()
    out = fork_map(lambda i: (i * i, os.getpid()), [3, 1, 2, 0], workers=2)
    assert [v for v, _ in out] == [9, 1, 4, 0]
    assert all(pid != parent for _, pid in out)
    assert fork_map(lambda i: os.getpid(), [0, 1], workers=1) == [parent, parent]


@needs_fork
def test_fork_map_passes_exceptions_on():
    def boom(i):
        if i == 1:
            raise InvalidValueError("bad piece", field="i", value=i)
        return i
    with pytest.raises(InvalidValueError, match="bad piece"):
        fork_map(boom, [0, 1, 2], workers=2)


@needs_fork
def test_components_in_workers_give_the_serial_result():
    nlp = islands()
    init = {v.key: (1.0 + v.time) * np.array([np.cos(v.time), np.sin(v.time)]) for v in nlp.variables}
    base = ALConfig(tol=1e-6, parallel_min_rows=1)
    serial = AugmentedLagrangian(base).solve(nlp, init, seed=3)
    par = AugmentedLagrangian(ALConfig(tol=1e-6, parallel_min_rows=1, workers=2)).solve(nlp, init, seed=3)
    assert serial.feasible and par.feasible
    assert serial.message == par.message and "components" in par.message
    for k in nlp.keys:
        np.testing.assert_array_equal(serial.values[k], par.values[k])
    np.testing.assert_array_equal(serial.violations, par.violations)
    assert (serial.iterations, serial.evaluations) == (par.iterations, par.evaluations)
    # the factors of the result are the caller's (they never travel to the workers and back)
    assert par.factors == nlp.factors


def test_solver_config_workers_must_be_a_positive_integer():
    from ftamp.errors import InputError
    from ftamp.solvers import SolverConfig

    for bad in (0, -1, 1.5, True):
        with pytest.raises(InputError, match="workers"):
            SolverConfig(workers=bad)


@needs_fork
def test_trajectory_phases_in_workers_give_the_same_solution(monkeypatch):
    """lab_1 with trajectories: the fixed-keyframes phases go to two workers and the solution
    (plan, keyframes, trajectories) is the one of the serial run."""
    import ftamp.nlp.solver as S
    from ftamp import api

    calls = []
    real = S.fork_map

    def spy(fn, items, workers):
        calls.append((len(items), workers))
        return real(fn, items, workers)

    monkeypatch.setattr(S, "fork_map", spy)
    serial = api.solve("lab_1", seed=0, time_limit=60)
    assert not calls
    par = api.solve("lab_1", seed=0, time_limit=60, workers=2)
    assert calls and all(n >= 2 and w == 2 for n, w in calls)
    assert serial.solved and par.solved and serial.plan == par.plan
    assert serial.keyframes and serial.trajectories
    assert serial.keyframes == par.keyframes
    assert serial.trajectories == par.trajectories


@needs_fork
def test_workers_write_through_their_own_stdio_objects():
    """A thread of the parent may hold sys.stderr's lock at the fork (the CLI's status line):
    workers get fresh stream objects, so a warning printed there cannot block on it."""
    import sys

    parent = (id(sys.stdout), id(sys.stderr))

    def probe(i):
        print("worker", i, file=sys.stderr)
        return (id(sys.stdout), id(sys.stderr))

    for ids in fork_map(probe, [0, 1], workers=2):
        assert ids[0] != parent[0] and ids[1] != parent[1]


@needs_fork
def test_a_dying_worker_does_not_hang_the_solve():
    """A worker killed mid-piece (OOM killer, a crash in native code) breaks the pool: the
    pieces are computed in the calling process instead of being waited for forever."""
    parent = os.getpid()

    def fragile(i):
        if os.getpid() != parent and i == 1:
            os._exit(1)  # dies like a crashed worker
        return i * 10

    assert fork_map(fragile, [0, 1, 2], workers=2) == [0, 10, 20]


def _ring(d):
    """Points on the unit circle, consecutive ones at least ``d`` apart (infeasible for d > 2)."""
    nlp = FactoredNLP(name="ring")
    for i in range(6):
        nlp.add_variable(Variable(f"x{i}", 2, VarType.GENERIC, entity="p", time=i, lower=-3, upper=3))
        nlp.add_factor(Circle(f"x{i}", 1.0))
    for i in range(5):
        nlp.add_factor(Dist(f"x{i}", f"x{i+1}", d))
    return nlp


@needs_fork
@pytest.mark.parametrize("d", [0.5, 2.5])
def test_restarts_in_workers_give_the_serial_result(monkeypatch, d):
    """Restarts of a large component: the next attempt runs speculatively in a forked process
    beside this one; the result (the attempt that ends the loop, the attempts and evaluations
    counted) is the serial one — for a feasible NLP (attempt 0 ends it: the speculative attempt
    is killed) and an infeasible one (every attempt runs)."""
    import ftamp.nlp.solver as solver_mod

    rounds = []
    real = solver_mod.fork_speculate

    def spy(fn, items, more, **kw):
        rounds.append(list(items))
        return real(fn, items, more, **kw)

    monkeypatch.setattr(solver_mod, "fork_speculate", spy)
    nlp = _ring(d)
    cfg = ALConfig(restarts=5, parallel_min_rows=1, split_components=False)
    serial = AugmentedLagrangian(cfg).solve(nlp, seed=1)
    assert all(len(r) == 1 for r in rounds)
    rounds.clear()
    par = AugmentedLagrangian(ALConfig(restarts=5, parallel_min_rows=1, split_components=False,
                                       workers=2)).solve(nlp, seed=1)
    assert serial.feasible == (d < 2) == par.feasible
    assert rounds == ([[0, 1]] if d < 2 else [[0, 1], [2, 3], [4]])
    assert (serial.status, serial.message, serial.attempts, serial.evaluations, serial.iterations) == \
        (par.status, par.message, par.attempts, par.evaluations, par.iterations)
    assert serial.attempts == (1 if d < 2 else 5)
    for k in nlp.keys:
        np.testing.assert_array_equal(serial.values[k], par.values[k])
    np.testing.assert_array_equal(serial.violations, par.violations)
    assert par.factors == nlp.factors


@needs_fork
def test_fork_speculate_stops_and_kills_the_rest():
    """Results in order; the first ``more(result) is False`` ends it without waiting for the
    speculative pieces still running (here: one that would sleep for a minute)."""
    import time

    from ftamp.parallel import fork_speculate

    def piece(i):
        if i == 2:
            time.sleep(60)
        return i * 10, os.getpid()

    t = time.perf_counter()
    out = fork_speculate(piece, [0, 1, 2], lambda r: r[0] < 10)
    assert [v for v, _ in out] == [0, 10] and time.perf_counter() - t < 30
    assert out[0][1] == os.getpid() and out[1][1] != os.getpid()
    seen = []
    out = fork_speculate(lambda i: i, [5, 6, 7], lambda r: seen.append(r) or True)
    assert out == [5, 6, 7] and seen == [5, 6, 7]      # ``more`` sees every result once
    with pytest.raises(InvalidValueError, match="bad piece"):
        fork_speculate(lambda i: (_ for _ in ()).throw(InvalidValueError("bad piece", field="i", value=i))
                       if i == 1 else i, [0, 1], lambda r: True)


@needs_fork
def test_fork_speculate_does_not_wait_for_a_stuck_child():
    """A child that sends nothing within ``wait_s`` after this process's own piece is killed and
    its piece computed here (here: the child sleeps, the parent's copy does not)."""
    import time

    from ftamp.parallel import fork_speculate

    parent = os.getpid()

    def piece(i):
        if os.getpid() != parent:
            time.sleep(60)
        return i, os.getpid()

    t = time.perf_counter()
    out = fork_speculate(piece, [0, 1], lambda r: True, wait_s=0.5)
    assert [v for v, _ in out] == [0, 1] and all(pid == parent for _, pid in out)
    assert time.perf_counter() - t < 30


def test_forget_pools_leaves_no_pool_for_the_exit_hook_to_wake():
    """The SIGTERM path: after forget_pools, concurrent.futures' exit hook writes to no pool's
    wake-up pipe (a write to a descriptor an interrupted close left behind would fail)."""
    import concurrent.futures.process as cfp
    import multiprocessing as mp

    from ftamp.parallel import forget_pools

    ex = cfp.ProcessPoolExecutor(1, mp_context=mp.get_context("fork"))
    try:
        assert ex.submit(abs, -3).result(timeout=30) == 3
        sent = []
        wake = next(w for t, w in cfp._threads_wakeups.items()
                    if t is ex._executor_manager_thread)
        wake._writer = type("Pipe", (), {"send_bytes": lambda self, b: sent.append(b),
                                         "close": lambda self: None})()
        forget_pools()
        wake.wakeup()                              # what the exit hook calls
        assert sent == []
    finally:                                       # as on SIGTERM: the workers killed first
        for p in list(ex._processes.values()):
            p.kill()
        ex.shutdown(wait=False, cancel_futures=True)
