"""``ftamp solve`` stopped from outside: SIGTERM stops the run and its children and exits 143,
SIGKILL of the parent takes its forked NLP workers along; and the other ways a run must end
before it wastes a solve (an ``--out`` that cannot be written is exit 2 before solving).

The first tests start ``ftamp solve`` in a subprocess with ``TMPDIR`` pointing to a fresh folder,
wait until it has the child they are about (a ``downward`` search, forked NLP workers), send the
signal and check: the exit code within a few seconds, the message, no process left that it
started, nothing left in its temporary folder and no half-written ``--out``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ftamp.cli import EXIT_BAD_INPUT, EXIT_TERMINATED, main

try:
    import psutil
except ImportError:  # pragma: no cover - psutil is in requirements.lock; /proc otherwise
    psutil = None

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="reads /proc and relies on fork")
two_cores = pytest.mark.skipif((os.cpu_count() or 1) < 2,
                               reason="forked NLP workers need two cores")

#: a process that exits on a signal must be gone within this many seconds (generous: 2 shared
#: cores, a Python process tearing down)
EXIT_WITHIN_S = 10.0
#: how long a solve may take to reach the state a test waits for
REACH_WITHIN_S = 150.0


# ---------------------------------------------------------------------------------------------
# processes, without psutil if need be

def _proc_table() -> dict[int, tuple[int, str, str]]:
    """{pid: (ppid, name, state)} of every process (from /proc)."""
    table = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat", encoding="utf-8", errors="replace") as f:
                stat = f.read()
        except OSError:
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        table[int(d)] = (int(fields[1]), name, fields[0])
    return table


def _descendants(pid: int) -> dict[int, str]:
    """{pid: name} of the living processes whose parent chain leads to ``pid``."""
    if psutil is not None:
        try:
            return {c.pid: c.name() for c in psutil.Process(pid).children(recursive=True)
                    if c.status() != psutil.STATUS_ZOMBIE}
        except psutil.Error:
            return {}
    table = _proc_table()
    kids: dict[int, list[int]] = {}
    for p, (pp, _, _) in table.items():
        kids.setdefault(pp, []).append(p)
    out, todo = {}, list(kids.get(pid, []))
    while todo:
        p = todo.pop()
        if table[p][2] != "Z":
            out[p] = table[p][1]
        todo += kids.get(p, [])
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="utf-8", errors="replace") as f:
            stat = f.read()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2:].split()[0] != "Z"


def _cmdline(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode("utf-8", "replace")
    except OSError:
        return ""


def _cwd(pid: int) -> str:
    try:
        return os.readlink(f"/proc/{pid}/cwd")
    except OSError:
        return ""


def _strays(marker: str, tmpdir: Path) -> list[str]:
    """Processes anywhere on the machine that the run started: a command line with ``marker``
    (the run's unique ``--out``: forked workers share their parent's) or a working folder in
    its ``TMPDIR`` (the planner runs in a scratch folder there)."""
    me = os.getpid()
    out = []
    for pid, (_, name, state) in _proc_table().items():
        if pid == me or state == "Z":
            continue
        if marker in _cmdline(pid) or _cwd(pid).startswith(str(tmpdir)):
            out.append(f"{pid} {name}: {_cmdline(pid)[:120]}")
    return out


class _Run:
    """``python -m ftamp.cli ARGS`` with ``TMPDIR`` = a fresh folder; output into files (a
    pipe would keep the test waiting for as long as an orphan holds it open)."""

    def __init__(self, tmp_path: Path, *args: str, out: bool = True):
        self.tmp = tmp_path / "tmpdir"
        self.tmp.mkdir()
        self.out = tmp_path / "result"
        self.err_path = tmp_path / "stderr.txt"
        env = dict(os.environ, TMPDIR=str(self.tmp), OPENBLAS_NUM_THREADS="1")
        args += ("--out", str(self.out)) if out else ("--store", str(self.out / "s.jsonl"))
        with open(self.err_path, "wb") as err:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "ftamp.cli", *args, "-q"],
                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err, env=env,
                cwd=tmp_path)
        self.seen: dict[int, str] = {}

    @property
    def stderr(self) -> str:
        return self.err_path.read_text(errors="replace")

    def wait_for_child(self, want) -> dict[int, str]:
        """Poll until a descendant satisfies ``want(name)``; returns all descendants then."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < REACH_WITHIN_S:
            if self.proc.poll() is not None:
                pytest.fail(f"ftamp exited ({self.proc.returncode}) before the state this test "
                            f"needs:\n{self.stderr[-3000:]}")
            kids = _descendants(self.proc.pid)
            self.seen.update(kids)
            if any(want(n) for n in kids.values()):
                return kids
            time.sleep(0.02)
        pytest.fail(f"no such child process within {REACH_WITHIN_S} s")

    def kill_leftovers(self) -> None:
        for pid in list(self.seen) + [self.proc.pid]:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:  # pragma: no cover
            pass


def _gone_within(pids, seconds: float) -> list[int]:
    t0 = time.monotonic()
    left = [p for p in pids if _alive(p)]
    while left and time.monotonic() - t0 < seconds:
        time.sleep(0.05)
        left = [p for p in left if _alive(p)]
    return left


def _is_worker(name: str) -> bool:
    return name.startswith("python")


def _sigterm_and_check(run: _Run, *, out_left: bool = False) -> None:
    kids = dict(_descendants(run.proc.pid))
    run.seen.update(kids)
    t0 = time.monotonic()
    run.proc.send_signal(signal.SIGTERM)
    try:
        code = run.proc.wait(EXIT_WITHIN_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"ftamp did not exit within {EXIT_WITHIN_S} s of SIGTERM")
    took = time.monotonic() - t0
    assert code == EXIT_TERMINATED, (code, run.stderr[-3000:])
    err = run.stderr
    assert "SIGTERM" in err and "terminated" in err, err
    assert "Traceback" not in err, err
    left = _gone_within(run.seen, 3.0)
    assert not left, f"still running {took:.1f} s after SIGTERM: " + \
        ", ".join(f"{p} {run.seen[p]}" for p in left)
    assert not _strays(str(run.out), run.tmp), _strays(str(run.out), run.tmp)
    assert sorted(os.listdir(run.tmp)) == [], "temporary files left behind"
    assert run.out.exists() == out_left
    assert not [p.name for p in run.out.parent.iterdir() if p.name.startswith(".result.")]


@linux_only
def test_sigterm_while_fast_downward_searches(tmp_path):
    """A blind A* search keeps ``downward`` busy for seconds on lab_5; SIGTERM then: exit 143
    with a message, the search killed (its process group), its scratch folder removed."""
    run = _Run(tmp_path, "solve", "lab_5", "--nlp-workers", "2",
               "--option", "planner_search=astar-blind")
    try:
        run.wait_for_child(lambda n: n == "downward")
        time.sleep(0.3)
        _sigterm_and_check(run)
    finally:
        run.kill_leftovers()


@linux_only
@two_cores
def test_sigterm_while_forked_nlp_workers_compute(tmp_path):
    """two_robot_stack's trajectory phases run in two forked workers; SIGTERM then: exit 143,
    the workers killed at once (not left blocking on a pipe), nothing left in TMPDIR."""
    run = _Run(tmp_path, "solve", "two_robot_stack", "--nlp-workers", "2")
    try:
        run.wait_for_child(_is_worker)
        time.sleep(0.2)
        _sigterm_and_check(run)
    finally:
        run.kill_leftovers()


@linux_only
@two_cores
def test_sigkill_of_the_parent_takes_the_forked_workers_along(tmp_path):
    """SIGKILL cannot be handled: the workers must notice by themselves (the kernel's
    parent-death signal) and exit within a few seconds instead of blocking for minutes."""
    run = _Run(tmp_path, "solve", "two_robot_stack", "--nlp-workers", "2")
    try:
        kids = run.wait_for_child(_is_worker)
        workers = [p for p, n in kids.items() if _is_worker(n)]
        run.proc.send_signal(signal.SIGKILL)
        run.proc.wait(EXIT_WITHIN_S)
        left = _gone_within(workers, EXIT_WITHIN_S)
        assert not left, f"forked workers {left} outlived their SIGKILLed parent"
        assert not _strays(str(run.out), run.tmp)
    finally:
        run.kill_leftovers()


@linux_only
def test_sigterm_stops_a_benchmark_and_its_job_workers(tmp_path):
    """``ftamp bench``: SIGTERM kills the running job's worker (its own process group), exits
    143; the store stays (the records so far: none here), a rerun would resume."""
    run = _Run(tmp_path, "bench", "--problems", "lab_5", "--solvers", "fnpp_trng", "--seeds",
               "1", "--workers", "1", "--nlp-workers", "1", out=False)
    try:
        run.wait_for_child(lambda n: n == "downward")
        _sigterm_and_check(run, out_left=True)
        assert (run.out / "s.jsonl").read_text() == ""
    finally:
        run.kill_leftovers()


# ---------------------------------------------------------------------------------------------
# an --out that cannot be written: exit 2 before solving, naming the path

@pytest.fixture
def no_solve(monkeypatch):
    """Make any solve fail loudly: these runs must stop before one."""
    from ftamp import api

    def refuse(*a, **k):
        raise AssertionError("the solve started although --out cannot be written")

    monkeypatch.setattr(api, "solve", refuse)
    monkeypatch.setattr(api, "_domain", refuse)


@pytest.mark.parametrize("under", ["child", "child/grandchild"])
def test_out_under_a_file_is_bad_input_before_solving(tmp_path, capsys, no_solve, under):
    a_file = tmp_path / "notes.txt"
    a_file.write_text("a file, not a folder\n")
    out = a_file / under
    code = main(["solve", "pick_place", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT, err
    assert str(out) in err and "--out" in err and str(a_file) in err
    assert "Traceback" not in err
    assert a_file.read_text() == "a file, not a folder\n"


def test_out_in_a_read_only_folder_is_bad_input_before_solving(tmp_path, capsys, no_solve):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as root: a 0o500 folder is writable (the path-under-a-file "
                        "tests cover the check)")
        out = ro / "result"
        code = main(["solve", "pick_place", "--out", str(out)])
        err = capsys.readouterr().err
        assert code == EXIT_BAD_INPUT, err
        assert str(out) in err and "not writable" in err
        assert not out.exists()
    finally:
        ro.chmod(0o700)


def test_api_solve_refuses_an_out_under_a_file_before_solving(tmp_path, monkeypatch):
    from ftamp import api
    from ftamp.errors import InputError

    def refuse(*a, **k):
        raise AssertionError("the solve started although out cannot be written")

    monkeypatch.setattr(api, "_domain", refuse)
    a_file = tmp_path / "f"
    a_file.write_text("")
    with pytest.raises(InputError, match="is a file") as info:
        api.solve("pick_place", out=a_file / "x" / "y")
    assert info.value.field == "out" and info.value.value == str(a_file / "x" / "y")


# ---------------------------------------------------------------------------------------------
# SIGTERM where an exception cannot be raised, or must not be

_FRAGILE = r'''
import logging, signal, sys, time, types
from ftamp import cli

case = sys.argv[1]
if case == "logging":
    # SIGTERM while logging's code runs (e.g. its lock released in an at-fork callback): the
    # exception is not raised there but 10 ms later, in ordinary code
    def fake_main(argv):
        frame = types.SimpleNamespace(f_code=types.SimpleNamespace(co_filename=logging.__file__))
        cli._on_sigterm(signal.SIGTERM, frame)          # returns: deferred
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 0
        time.sleep(2.0)                                   # the deferred one arrives here
        return 0
elif case == "waiting":
    # SIGTERM while the main thread waits inside threading's code: deferred a bounded number
    # of times, then raised there (the test plays the alarm itself)
    def fake_main(argv):
        code = types.SimpleNamespace(co_filename=cli.threading.__file__)
        frame = types.SimpleNamespace(f_code=code)
        for n in range(100):
            cli._on_sigterm(signal.SIGALRM if n else signal.SIGTERM, frame)
            signal.setitimer(signal.ITIMER_REAL, 0)
        return 0
elif case in ("finaliser", "finaliser_done"):
    # raised inside a finaliser, where Python only prints it and goes on: raised again later,
    # silently; a run that returns before that still exits 143
    class Finalised:
        def __del__(self):
            cli._on_sigterm(signal.SIGTERM, None)

    def fake_main(argv):
        Finalised()
        if case == "finaliser":
            time.sleep(2.0)
        return 0
cli._main = fake_main
t0 = time.monotonic()
code = cli.main([])
print(code, round(time.monotonic() - t0, 2), len(cli._term_requested))
'''


@linux_only
@pytest.mark.parametrize("case", ["logging", "waiting", "finaliser", "finaliser_done"])
def test_sigterm_where_it_cannot_be_raised_still_exits_143(case):
    run = subprocess.run([sys.executable, "-c", _FRAGILE, case], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0, run.stderr
    code, took, calls = run.stdout.split()
    assert int(code) == EXIT_TERMINATED, run.stderr
    if case == "waiting":
        from ftamp.cli import _DEFER_MAX
        assert int(calls) == _DEFER_MAX + 1
    if case != "finaliser_done":
        assert float(took) < 1.0                   # not after the 2 s sleep: raised in it
    assert "terminated (SIGTERM)" in run.stderr
    assert "Traceback" not in run.stderr and "Exception ignored" not in run.stderr, run.stderr
