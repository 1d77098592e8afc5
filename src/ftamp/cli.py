"""The ``ftamp`` command line.

Subcommands::

    ftamp solve PROBLEM [--solver S] [--seed N] [--time-limit T] [--out DIR] [--no-trajectory]
                        [--option KEY=VALUE ...] [--json] [--quiet | --verbose]
    ftamp list                                   built-in problems and solvers
    ftamp check PROBLEM [--json]                 check a problem's initial state (exit 0 / 2)
    ftamp show SOLUTION [--problem P] [--out FILE]      write the browser viewer (HTML)
    ftamp validate SOLUTION [--problem P]        run the independent validator
    ftamp graph PROBLEM --plan "a;b;c" [--out FILE] [--trajectories] [--hide TYPE ...]
    ftamp tree PROBLEM --out DIR [--solver meta|meta_opt|meta_sampling] [--seed N]
                       [--time-limit T] [--trajectory]   draw one run's computation tree
    ftamp demo [--out DIR]                       solve pick_place, write everything
    ftamp dataset NAME --n N --out DIR [--seed S] [--workers W] [--ray ADDR] [--param K=V ...]
                                                 generate a learning dataset (resumable)
    ftamp dataset --list                         the datasets that can be generated
    ftamp train MODEL --data DIR --out FILE [--seed S] [--size small|full]
                                                 train a learned model into a model file
    ftamp train --list                           the models that can be trained

PROBLEM is a built-in problem name (``ftamp list``) or a YAML/JSON problem file.

Exit codes:

    0    solved (validate: the solution is valid)
    1    no plan within the limits (time, search space)
    2    bad input: malformed problem or solution file, unknown name, bad option
         (the message goes to stderr, nothing is written to --out)
    3    the solution failed validation, the validator is not available (validate), or an
         internal error
    130  interrupted (Ctrl-C)
    143  terminated (SIGTERM): child processes (the planner, forked NLP workers, benchmark jobs)
         are stopped and temporary files removed before it exits; --out is complete or untouched

Progress goes to stderr: one updating status line on a terminal, plain log lines otherwise;
``--quiet`` silences it. ``--json`` prints exactly one JSON object on stdout.
"""

from __future__ import annotations

import os

# The solvers do many small dense products: OpenBLAS worker threads only contend with each
# other there (one thread is several times faster; docs/benchmarks.md). Set before numpy is
# imported; a value the user set is kept.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import math  # noqa: E402
import signal  # noqa: E402
import sys  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from pathlib import Path  # noqa: E402

from ftamp.errors import InputError  # noqa: E402

__all__ = ["main", "EXIT_SOLVED", "EXIT_NO_PLAN", "EXIT_BAD_INPUT", "EXIT_FAILED",
           "EXIT_INTERRUPTED", "EXIT_TERMINATED"]

EXIT_SOLVED = 0
EXIT_NO_PLAN = 1
EXIT_BAD_INPUT = 2
EXIT_FAILED = 3
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM

_EPILOG = """exit codes:
  0    solved (validate: the solution is valid)
  1    no plan within the limits
  2    bad input (malformed file, unknown name, bad option); nothing is written to --out
  3    validation failed, validator unavailable (validate) or internal error
  130  interrupted
  143  terminated (SIGTERM); child processes stopped, temporary files removed
"""


class _ArgParser(argparse.ArgumentParser):
    """argparse that exits with code 2 *through* :func:`main` (never ``sys.exit`` elsewhere)."""

    def error(self, message):  # noqa: D401 - argparse API
        raise _UsageError(f"{self.prog}: error: {message}")


class _UsageError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# progress

class _Progress:
    """Progress callback: an updating status line on a TTY, log lines otherwise."""

    def __init__(self, stream, *, quiet: bool, verbose: bool, limit: float) -> None:
        self.stream = stream
        self.quiet = quiet
        self.verbose = verbose
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.limit = limit
        self.t0 = time.perf_counter()
        self.nlps = 0
        self.plans: set[tuple] = set()
        self.n_plans = 0
        self.last_event = ""
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._width = 0

    def __enter__(self):
        if self.tty and not self.quiet:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2.0)
        if self.tty and not self.quiet and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()
        return False

    def _tick(self) -> None:
        while not self._stop.wait(0.5):
            self._draw()

    def _line(self) -> str:
        el = time.perf_counter() - self.t0
        return (f"[{el:6.1f}/{self.limit:.0f} s] NLPs solved: {self.nlps}  plans tried: "
                f"{max(self.n_plans, len(self.plans))}" + (f"  ({self.last_event})" if self.last_event else ""))

    def _draw(self) -> None:
        with self._lock:
            line = self._line()
            pad = max(0, self._width - len(line))
            self.stream.write("\r" + line + " " * pad)
            self.stream.flush()
            self._width = len(line)

    def __call__(self, ev: dict) -> None:
        kind = str(ev.get("event", ""))
        # solvers that keep counters send them ("nlp_count", "plans"); otherwise count events
        if isinstance(ev.get("nlp_count"), int):
            self.nlps = ev["nlp_count"]
        elif kind == "nlp":
            self.nlps += 1
        if ev.get("plan") is not None:
            self.plans.add(tuple(ev["plan"]))
        if isinstance(ev.get("plans"), int):
            self.n_plans = max(self.n_plans, ev["plans"])
        feas = ev.get("feasible")
        self.last_event = kind + ("" if feas is None else (" feasible" if feas else " infeasible"))
        if self.quiet:
            return
        if self.tty:
            self._draw()
        else:
            el = ev.get("elapsed", time.perf_counter() - self.t0)
            extra = ""
            if self.verbose:
                extra = " " + json.dumps({k: v for k, v in ev.items() if k not in ("event",)},
                                         default=str)
            elif "plan" in ev:
                extra = f" plan={';'.join(ev['plan'])}"
            counts = f" nlps={self.nlps} plans={max(self.n_plans, len(self.plans))}"
            self.stream.write(f"ftamp: {float(el):7.2f}s {self.last_event}{counts}{extra}\n")
            self.stream.flush()


# ---------------------------------------------------------------------------------------------
# subcommands

def _parser() -> argparse.ArgumentParser:
    p = _ArgParser(prog="ftamp", description="Factored Task and Motion Planning (PNTC).",
                   epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", metavar="COMMAND", parser_class=_ArgParser)
    sub.required = True

    def common_solve(sp):
        sp.add_argument("--solver", default=None, help="solver name (default: fnpp_trng if "
                        "available, else single_plan; see `ftamp list`)")
        sp.add_argument("--seed", type=int, default=0)
        sp.add_argument("--time-limit", type=_seconds, default=100.0, metavar="SECONDS",
                        help="seconds for the search (loading and building the problem come "
                        "before it and are not counted; the summary prints them as setup)")
        sp.add_argument("--no-trajectory", action="store_true",
                        help="stop at feasible keyframes (no trajectory optimisation)")
        sp.add_argument("--nlp-workers", type=int, default=None, metavar="N",
                        help="processes for an NLP's independent components, e.g. the "
                        "trajectory phases (default: up to 4 cores; results do not depend on it)")
        sp.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="solver option (e.g. soft_conflicts=0, planner_search=lama-first); "
                        "repeatable; numbers are parsed")
        sp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
        g = sp.add_mutually_exclusive_group()
        g.add_argument("-q", "--quiet", action="store_true", help="no progress output")
        g.add_argument("-v", "--verbose", action="store_true", help="detailed progress and logs")

    s = sub.add_parser("solve", help="solve a problem", epilog=_EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    s.add_argument("problem", help="built-in problem name or problem file (YAML/JSON)")
    s.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="write solution.json, summary.txt, keyframe PNGs and viewer.html here")
    s.add_argument("--plan", default=None, metavar='"a;b;c"',
                   help="solve this task plan alone; if it is infeasible, explain why (its "
                   "minimal infeasible subgraph, drawn into DIR/conflict.svg with --out), exit 1")
    common_solve(s)

    ls = sub.add_parser("list", help="list built-in problems and solvers")
    ls.add_argument("--solver", metavar="NAME",
                    help="list this solver's options (--option KEY=VALUE) with their defaults")

    ck = sub.add_parser("check", help="check a problem file's initial state (clearances, "
                        "robots at q_init, joint limits)", epilog=_EPILOG,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    ck.add_argument("problem", help="built-in problem name or problem file (YAML/JSON)")
    ck.add_argument("--json", action="store_true", help="print one JSON object on stdout")

    sh = sub.add_parser("show", help="write the browser viewer of a solution")
    sh.add_argument("solution", type=Path)
    sh.add_argument("--problem", default=None,
                    help="problem (default: the solution's problem file or built-in name)")
    sh.add_argument("--out", type=Path, default=None, metavar="FILE",
                    help="HTML file (default: viewer.html next to the solution)")

    v = sub.add_parser("validate", help="validate a solution file", epilog=_EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    v.add_argument("solution", type=Path)
    v.add_argument("--problem", default=None)
    v.add_argument("--json", action="store_true")

    sa = sub.add_parser("sample", help="many diverse keyframe solutions of one plan (MCTS, ch. 6)")
    sa.add_argument("problem", help="built-in problem name or problem file (YAML/JSON)")
    sa.add_argument("--plan", default=None, metavar='"a;b;c"',
                    help="the task plan (default: the problem file's fixed plan, else the "
                         "first plan fnpp_trng solves)")
    sa.add_argument("--n", type=int, default=100, help="samples wanted (default 100)")
    sa.add_argument("--time-limit", type=float, default=60.0, metavar="SECONDS",
                    help="budget in seconds (default 60)")
    sa.add_argument("--seed", type=int, default=0)
    sa.add_argument("--out", type=Path, default=None, metavar="DIR",
                    help="write sample_NNN.json (solution files) and viewers of the first four")
    sa.add_argument("--warm-start", default=None, metavar="FILE",
                    help="Tree-warm: start the tree from this family's file")
    sa.add_argument("--save-warm-start", type=Path, default=None, metavar="FILE",
                    help="write this run's tree (a Tree-warm file for the family's next "
                         "problem, or for --option warm_start=FILE of a solver)")
    sa.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    sa.add_argument("-q", "--quiet", action="store_true")

    g = sub.add_parser("graph", help="draw the factored NLP of a task plan")
    g.add_argument("problem")
    g.add_argument("--plan", required=True, help='actions separated by ";", e.g. '
                   '"pick B Q B_init;place B Q red_table"')
    g.add_argument("--out", type=Path, default=Path("factor_graph.png"), metavar="FILE",
                   help="PNG/SVG/PDF (default: factor_graph.png)")
    g.add_argument("--trajectories", action="store_true", help="include trajectory variables")
    g.add_argument("--waypoints", type=int, default=5,
                   help="waypoints per phase with --trajectories (default 5)")
    g.add_argument("--hide", action="append", default=[], metavar="TYPE",
                   help="factor type to leave out (e.g. Collision); repeatable")

    t = sub.add_parser("tree", help="draw the TAMP Computation Tree of one meta-solver run "
                       "(SVG, and PNG with matplotlib)", epilog=_EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    t.add_argument("problem", help="built-in problem name or problem file (YAML/JSON)")
    t.add_argument("--solver", default="meta",
                   help="a meta-solver: meta (default), meta_opt or meta_sampling")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--time-limit", type=_seconds, default=60.0, metavar="SECONDS",
                   help="seconds for the search (default 60); no plan within it still draws "
                   "the tree (exit 1)")
    t.add_argument("--trajectory", action="store_true",
                   help="also optimise the trajectory of a goal node (default: keyframes only, "
                   "as in the thesis' benchmark)")
    t.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="solver option (e.g. max_level=5); repeatable; numbers are parsed")
    t.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="write tree.svg, tree.png (with matplotlib) and solution.json here")
    t.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    t.add_argument("-q", "--quiet", action="store_true", help="no progress output")

    b = sub.add_parser("bench", help="run problems × solvers × seeds (resumable) and print the "
                       "table beside the thesis' numbers")
    b.add_argument("--problems", default="lab_1,lab_2,lab_3,lab_4,lab_5",
                   help="comma-separated built-in names or files (default: lab_1..lab_5)")
    b.add_argument("--solvers", default="fnpp_trng", help="comma-separated solver names")
    b.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 (default 10)")
    b.add_argument("--first-seed", type=int, default=0, metavar="K",
                   help="start the seeds at K: seeds K..K+N-1 (default 0), e.g. to add seeds "
                   "to a store or split one table over machines")
    b.add_argument("--time-limit", type=_seconds, default=100.0, metavar="SECONDS")
    b.add_argument("--store", type=Path, default=Path("out/bench/results.jsonl"),
                   help="JSON-lines result store; an interrupted run resumes from it")
    b.add_argument("--workers", type=int, default=2, help="local processes (default 2)")
    b.add_argument("--nlp-workers", type=int, default=1, metavar="N",
                   help="processes per run for an NLP's independent components, e.g. the "
                   "trajectory phases (default 1; use with --workers 1)")
    b.add_argument("--ray", default=None, metavar="auto|ADDRESS|local",
                   help="run on a Ray cluster instead of the local pool")
    b.add_argument("--no-trajectory", action="store_true")
    b.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="solver option (e.g. soft_conflicts=0); repeatable; numbers are parsed")
    b.add_argument("--table", type=Path, default=None, metavar="FILE",
                   help="also write the markdown table here")
    b.add_argument("--plots", type=Path, default=None, metavar="DIR",
                   help="also write time.png, nlps.png and success.png here")
    b.add_argument("-q", "--quiet", action="store_true")

    ds = sub.add_parser("dataset", help="generate a learning dataset (resumable: run again to "
                        "continue or, with a larger --n, to extend)", epilog=_EPILOG,
                        formatter_class=argparse.RawDescriptionHelpFormatter)
    ds.add_argument("name", nargs="?", help="dataset name (see --list)")
    ds.add_argument("--list", action="store_true", help="list the datasets and their parameters")
    ds.add_argument("--n", type=int, default=None, help="items wanted")
    ds.add_argument("--out", type=Path, default=None, metavar="DIR",
                    help="dataset folder (manifest.json, shards/, jobs.jsonl)")
    ds.add_argument("--seed", type=int, default=0)
    ds.add_argument("--workers", type=int, default=None,
                    help="local processes (default: the CPU count, at most 4)")
    ds.add_argument("--chunk", type=int, default=None,
                    help="indices per job and shard (default: the folder's, else 16)")
    ds.add_argument("--ray", default=None, metavar="auto|ADDRESS|local",
                    help="run on a Ray cluster instead of the local pool (the workers must see "
                    "DIR at the same path)")
    ds.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="generator parameter (see --list); repeatable; numbers are parsed")
    ds.add_argument("-q", "--quiet", action="store_true", help="no progress output")

    tr = sub.add_parser("train", help="train a learned model on a dataset folder into a model "
                        "file", epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    tr.add_argument("model", nargs="?", help="model name (see --list)")
    tr.add_argument("--list", action="store_true", help="list the models")
    tr.add_argument("--data", type=Path, default=None, metavar="DIR", help="dataset folder")
    tr.add_argument("--out", type=Path, default=None, metavar="FILE", help="model file (.npz)")
    tr.add_argument("--seed", type=int, default=0)
    tr.add_argument("--size", choices=("small", "full"), default="small",
                    help="small: the reduced model (CPU, minutes; default); full: the thesis' "
                    "size (hours on a CPU: meant for a GPU machine)")
    tr.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    tr.add_argument("-q", "--quiet", action="store_true", help="no progress output")

    d = sub.add_parser("demo", help="solve the default problem with the default solver and "
                       "write everything", epilog=_EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    d.add_argument("--out", type=Path, default=Path("out/demo"), metavar="DIR")
    d.add_argument("--json", action="store_true")
    gq = d.add_mutually_exclusive_group()
    gq.add_argument("-q", "--quiet", action="store_true")
    gq.add_argument("-v", "--verbose", action="store_true")
    return p


def _err(msg: str) -> None:
    sys.stderr.write(f"ftamp: error: {msg}\n")
    sys.stderr.flush()


def _validated(problem, sol, workers: int = 1):
    """(validated: bool | None, report | None)"""
    from ftamp import api

    if not sol.keyframes or not api.validator_available():
        return None, None
    rep = api.validate(problem, sol, workers=workers)
    return bool(rep.ok), rep


def _default_nlp_workers() -> int:
    return max(1, min(4, os.cpu_count() or 1))


def _parse_options(items) -> dict:
    """``--option KEY=VALUE`` items → solver options (values parsed as JSON where they are)."""
    options = {}
    for item in items:
        key, sep, val = item.partition("=")
        if not sep or not key:
            raise InputError("expected KEY=VALUE", field="--option", value=item)
        try:
            options[key] = json.loads(val)
        except ValueError:
            options[key] = val
    return options


def _seconds(text: str) -> float:
    """``--time-limit``: a positive, finite number of seconds (``inf``/``nan`` are refused)."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (0.0 < v < math.inf):
        raise argparse.ArgumentTypeError(f"must be a positive, finite number of seconds, "
                                         f"got {text!r}")
    return v


def _solution_file(path: Path) -> Path:
    """Refuse (InputError, exit 2) a SOLUTION argument that is not a readable text file, or
    that is a problem file, before :meth:`Solution.load` reads it; never echoes its contents."""
    src = str(path)
    if path.is_dir():
        raise InputError("is a folder, not a solution file (solution.json inside it?)", source=src)
    if not path.exists():
        raise InputError("solution file not found", source=src)
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise InputError(f"cannot read the solution file: {exc.strerror or type(exc).__name__}",
                         source=src) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a solution file: not UTF-8 text (binary? byte {exc.start})",
                         source=src) from None
    if "\x00" in text:
        raise InputError("not a solution file: binary data (a NUL byte)", source=src)
    hint = ("this is a problem file, not a solution; use `ftamp check PROBLEM` to check it or "
            "`ftamp solve PROBLEM` to solve it")
    if path.suffix.lower() in (".yaml", ".yml"):
        raise InputError(hint, source=src)
    try:
        d = json.loads(text)
    except (ValueError, RecursionError):
        return path   # Solution.load says what is wrong (without the contents)
    if isinstance(d, dict) and (d.get("format") == "ftamp-problem/1"
                                or ("format" not in d and "robots" in d and "goal" in d)):
        raise InputError(hint, source=src)
    return path


def _cmd_check(args) -> int:
    from ftamp import api

    rep = api.check(args.problem)
    where = rep.source or rep.problem
    if args.json:
        sys.stdout.write(json.dumps({
            "ok": rep.ok, "problem": rep.problem, "problem_file": rep.source,
            "collision_margin": rep.margin,
            "findings": [{"kind": f.kind, "entities": list(f.entities), "value": f.value,
                          "limit": f.limit, "field": f.field, "message": f.message}
                         for f in rep.findings]}) + "\n")
    elif rep.ok:
        sys.stdout.write(f"{rep}\n")
    else:
        for f in rep.findings:
            sys.stdout.write(f"{where}: {f.field + ': ' if f.field else ''}{f}\n")
        n = len(rep.findings)
        _err(f"{where}: {n} problem{'s' if n != 1 else ''} in the initial state (no plan can "
             f"start from it)")
    return EXIT_SOLVED if rep.ok else EXIT_BAD_INPUT


def _run_solve(problem_arg: str, *, solver, seed, time_limit, trajectory, out, as_json, quiet,
               verbose, nlp_workers: int | None = None, options: dict | None = None,
               plan: str | None = None) -> int:
    from ftamp import api

    if nlp_workers is None:
        nlp_workers = _default_nlp_workers()
    elif nlp_workers < 1:
        raise InputError("must be at least 1", field="--nlp-workers", value=nlp_workers)

    prob = api.load(problem_arg)
    actions = None
    if plan is not None:
        actions = [a.strip() for a in plan.split(";") if a.strip()]
        if not actions:
            raise InputError("empty plan", field="--plan", value=plan)
        if solver is not None:
            raise InputError("--plan solves the given plan alone; leave out --solver",
                             field="--solver", value=solver)
    name = "given_plan" if actions is not None else solver or api.default_solver()
    from ftamp.solvers import get_solver

    if actions is None:
        get_solver(name)  # unknown name: exit 2 before anything else
    if out is not None:  # a file, a path under a file, an unwritable parent: before solving
        api._check_out(out, field="--out")
    t_setup = time.perf_counter()
    with _Progress(sys.stderr, quiet=quiet, verbose=verbose, limit=time_limit) as prog:
        sol = api.solve(prob, solver=None if actions is not None else name, seed=seed,
                        time_limit=time_limit, trajectory=trajectory, progress=prog,
                        workers=nlp_workers, plan=actions,
                        **({"options": options} if options else {}))
    # the time limit covers the search only: checking and building the problem come before it
    setup_s = max(0.0, time.perf_counter() - t_setup - float(sol.time_s))
    validated, rep = _validated(prob, sol, nlp_workers)
    why = None
    if actions is not None and not sol.solved and sol.conflicts:
        from ftamp.solvers.given_plan import explanation_of

        why = explanation_of(api._domain(prob), sol.plan, sol.conflicts[0])
    if out is not None:
        api.write_outputs(prob, sol, out, validated=validated)
        if why is not None:
            api.draw_explanation(prob, why, out / "conflict.svg")
    st = sol.stats or {}
    if sol.solved:
        code = EXIT_SOLVED if validated is not False else EXIT_FAILED
    elif sol.status == "error":
        code = EXIT_FAILED
    else:
        code = EXIT_NO_PLAN
    if as_json:
        obj = {
            "status": sol.status, "plan": list(sol.plan), "plan_length": sol.plan_length,
            "time_s": round(float(sol.time_s), 4), "nlp_count": int(st.get("nlp_calls", 0)),
            "plans_tried": int(st.get("plans_tried", 0)), "validated": validated,
            "violations": None if rep is None else [str(v) for v in rep.violations][:20],
            "seed": seed, "solver": name, "problem": prob.name,
            "problem_file": sol.problem_file, "message": sol.message,
            "out": None if out is None else str(out), "exit_code": code,
            "setup_s": round(setup_s, 4),
        }
        if actions is not None:
            obj["explanation"] = None if why is None else why.to_dict()
        sys.stdout.write(json.dumps(obj) + "\n")
    elif not quiet:
        sys.stdout.write(api.summary_text(sol, validated=validated))
        sys.stdout.write(f"setup:      {setup_s:.2f} s (checking and building the problem, "
                         f"before the time limit's clock)\n")
        if rep is not None and not rep.ok:
            for v in list(rep.violations)[:20]:
                sys.stdout.write(f"  violation: {v}\n")
        if out is not None:
            sys.stdout.write(f"wrote {out}/ (solution.json, summary.txt, keyframe PNGs, "
                             f"viewer.html)\n")
    return code


def _cmd_list(args) -> int:
    from ftamp.benchmarks import named_problem, problem_names
    from ftamp.solvers import solver_names
    from ftamp import api

    out = sys.stdout
    if args.solver:
        from ftamp.solvers import get_solver
        from ftamp.solvers.options import describe_options

        slv = get_solver(args.solver)
        out.write(f"{slv.name}: {slv.description}\noptions (--option KEY=VALUE; defaults of "
                  f"this solver):\n")
        for name, value, doc in describe_options(slv.options()):
            shown = "none" if value is None else (str(value).lower() if isinstance(value, bool)
                                                  else value)
            out.write(f"  {name} = {shown}\n      {doc}\n")
        return 0
    out.write("problems:\n")
    for n in problem_names():
        try:
            desc = (named_problem(n).description or "").strip().splitlines()
            desc = desc[0] if desc else ""
        except InputError as exc:  # a broken built-in file is reported, not fatal
            desc = f"(cannot be loaded: {exc})"
        out.write(f"  {n:<20s} {desc}\n")
    out.write("solvers:\n")
    default = api.default_solver()
    for n, d in sorted(solver_names().items()):
        out.write(f"  {n:<20s} {d}{'  [default]' if n == default else ''}\n")
    return 0


def _problem_for(sol, problem_arg):
    from ftamp import api

    return api.solution_problem(sol, problem_arg)


def _cmd_show(args) -> int:
    from ftamp import api
    from ftamp.viz.viewer import write_viewer

    sol = api.load_solution(_solution_file(args.solution))
    prob = _problem_for(sol, args.problem)
    out = args.out or (args.solution.parent / "viewer.html")
    if out.suffix.lower() not in (".html", ".htm"):
        raise InputError("viewer file must end in .html", field="--out", value=str(out))
    p = write_viewer(prob, sol, out)
    sys.stdout.write(f"{p}\n")
    return 0


def _cmd_validate(args) -> int:
    from ftamp import api

    sol = api.load_solution(_solution_file(args.solution))
    prob = _problem_for(sol, args.problem)
    if not api.validator_available():
        _err("the validator (ftamp.validate) is not available in this installation")
        return EXIT_FAILED
    rep = api.validate(prob, sol)
    if args.json:
        sys.stdout.write(json.dumps({"ok": bool(rep.ok),
                                     "violations": [str(v) for v in rep.violations]}) + "\n")
    else:
        sys.stdout.write(("valid" if rep.ok else "INVALID") + f": {args.solution}\n")
        for v in rep.violations:
            sys.stdout.write(f"  {v}\n")
    return EXIT_SOLVED if rep.ok else EXIT_FAILED


def _cmd_graph(args) -> int:
    from ftamp import api
    from ftamp.pntc.builder import BuildOptions, build_graph
    from ftamp.viz.graph_draw import draw_factor_graph
    from ftamp.viz.viewer import as_domain

    plan = [a.strip() for a in args.plan.split(";") if a.strip()]
    if not plan:
        raise InputError("empty plan", field="--plan", value=args.plan)
    if args.waypoints < 2:
        raise InputError("at least 2 waypoints", field="--waypoints", value=args.waypoints)
    if args.out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError("picture must end in .png, .svg or .pdf", field="--out",
                         value=str(args.out))
    domain = as_domain(api.load(args.problem))
    opts = BuildOptions(trajectories=args.trajectories, waypoints=args.waypoints)
    g = build_graph(domain, plan, opts)
    res = draw_factor_graph(g, args.out, hide=tuple(args.hide),
                            title=f"{args.problem}: {' ; '.join(plan)}")
    sys.stdout.write(f"{res.path}\n")
    return 0


def _cmd_tree(args) -> int:
    from ftamp import api
    from ftamp.solvers import get_solver
    from ftamp.solvers.meta import MetaSolver
    from ftamp.viz.tree import draw_tree

    try:
        slv = get_solver(args.solver)     # an unknown name: exit 2 naming it
    except InputError as exc:
        raise InputError(exc.message, field="--solver", value=args.solver) from None
    if not isinstance(slv, MetaSolver):
        raise InputError("only the meta-solvers record a computation tree (meta, meta_opt, "
                         "meta_sampling, meta_conflicts)", field="--solver", value=args.solver)
    api._check_out(args.out, field="--out")
    options = _parse_options(args.option)
    prob = api.load(args.problem)
    with _Progress(sys.stderr, quiet=args.quiet or args.json, verbose=False,
                   limit=args.time_limit) as prog:
        sol = api.solve(prob, solver=args.solver, seed=args.seed, time_limit=args.time_limit,
                        trajectory=args.trajectory, progress=prog, workers=1,
                        **({"options": options} if options else {}))
    args.out.mkdir(parents=True, exist_ok=True)
    sol.save(args.out / "solution.json")
    res = draw_tree(sol, args.out)
    code = EXIT_SOLVED if sol.solved else (EXIT_FAILED if sol.status == "error" else EXIT_NO_PLAN)
    if args.json:
        sys.stdout.write(json.dumps({
            "status": sol.status, "plan": list(sol.plan), "solver": sol.solver,
            "problem": prob.name, "seed": args.seed, "time_s": round(float(sol.time_s), 4),
            "message": sol.message, "nodes": res.nodes, "discrete": res.discrete,
            "numeric": res.numeric, "failed": res.failed, "svg": str(res.svg),
            "png": None if res.png is None else str(res.png), "exit_code": code}) + "\n")
    elif not args.quiet:
        sys.stdout.write(f"{sol.status}" + (f" ({sol.message})" if sol.message else "")
                         + (f": {' ; '.join(sol.plan)}" if sol.plan else "") + "\n")
        sys.stdout.write(f"tree: {res.nodes} nodes, {res.discrete} discrete and {res.numeric} "
                         f"numeric expansions ({res.failed} failed)\n")
        sys.stdout.write(f"wrote {res.svg}" + (f", {res.png}" if res.png else "")
                         + f", {args.out / 'solution.json'}\n")
    return code


# ---------------------------------------------------------------------------------------------

def _cmd_sample(args) -> int:
    import shutil
    import tempfile

    from ftamp import api
    from ftamp.viz.viewer import write_viewer

    if args.out is not None:
        api._check_out(args.out)
    if args.save_warm_start is not None:
        if args.save_warm_start.is_dir():
            raise InputError("the warm-start file to write is a folder", field="save_warm_start",
                             value=str(args.save_warm_start))
        api._check_out(args.save_warm_start.parent, field="save_warm_start")
    prob = api.load(args.problem)
    run = api.sample(prob, args.plan, n=args.n, time_limit=args.time_limit, seed=args.seed,
                     warm_start=args.warm_start)
    if args.save_warm_start is not None and run.tree is not None:
        args.save_warm_start.parent.mkdir(parents=True, exist_ok=True)
        run.tree.save(args.save_warm_start)
    if args.out is not None and run.solutions:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=args.out.parent, prefix=f".{args.out.name}.tmp-"))
        try:
            for i, sol in enumerate(run.solutions):
                sol.save(tmp / f"sample_{i:03d}.json")
                if i < 4:
                    write_viewer(prob, sol, tmp / f"viewer_{i:03d}.html")
            (tmp / "summary.json").write_text(json.dumps(run.to_dict(), indent=1) + "\n")
            if args.out.exists():
                shutil.rmtree(args.out)
            os.replace(tmp, args.out)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    code = EXIT_SOLVED if run.solutions and run.validated == len(run.solutions) else (
        EXIT_NO_PLAN if not run.solutions else EXIT_FAILED)
    if args.json:
        sys.stdout.write(json.dumps({**run.to_dict(), "out": None if args.out is None else
                                     str(args.out), "exit_code": code}) + "\n")
    elif not args.quiet:
        sys.stdout.write(f"{len(run.solutions)} samples of {' ; '.join(run.plan) or '(no plan)'} "
                         f"in {run.wall_s:.1f} s ({run.samples_per_s:.2f}/s), "
                         f"{run.validated} validated, coverage {run.coverage:.0f} cells\n")
    return code


def _cmd_bench(args) -> int:
    import math

    from ftamp.benchmarks.harness import (format_diverse_table, format_table, load_bench_problem,
                                          run_benchmark, run_tag, summarize)
    from ftamp import api
    from ftamp.benchmarks.meta_table import PROBLEMS as META_PROBLEMS
    from ftamp.benchmarks.meta_table import format_meta_table
    from ftamp.benchmarks.thesis import DIVERSE
    from ftamp.solvers import solver_names

    problems = [p for p in args.problems.split(",") if p]
    solvers = [s for s in args.solvers.split(",") if s]
    known = solver_names()
    for s in solvers:
        if s not in known:
            raise InputError(f"unknown solver (known: {', '.join(sorted(known))})",
                             field="--solvers", value=s)
    # bad input is exit 2 before anything runs: no job, no error record, no store file
    if not (math.isfinite(args.time_limit) and args.time_limit > 0):
        raise InputError("must be a positive number of seconds", field="--time-limit",
                         value=args.time_limit)
    if args.seeds < 1:
        raise InputError("must be at least 1 (runs seeds 0..N-1)", field="--seeds",
                         value=args.seeds)
    if args.first_seed < 0:
        raise InputError("must be at least 0", field="--first-seed", value=args.first_seed)
    if args.workers < 1:
        raise InputError("must be at least 1", field="--workers", value=args.workers)
    for p in problems:
        if Path(p).suffix in (".yaml", ".yml", ".json") and not Path(p).is_file():
            raise InputError("problem file not found", field="--problems", value=p)
        # an unknown name or a malformed file names itself; an infeasible initial state is
        # bad input here too (exit 2 before any job runs)
        api.check(load_bench_problem(p)).raise_for_findings()
    if args.ray and args.ray != "local":
        from ftamp.runner import find_ray_cluster

        try:
            find_ray_cluster(args.ray, hint="start one with `ray start --head` or use --ray local")
        except InputError as exc:
            raise InputError(exc.message, field="--ray", value=args.ray) from None
    total = len(problems) * len(solvers) * args.seeds
    if args.nlp_workers < 1:
        raise InputError("must be at least 1", field="--nlp-workers", value=args.nlp_workers)
    if args.nlp_workers > 1 and args.ray:
        # a Ray worker runs threads; forking it can leave a lock held in the child
        raise InputError("forked NLP workers are not used inside Ray workers; use 1",
                         field="--nlp-workers", value=args.nlp_workers)

    options = _parse_options(args.option)
    from ftamp.solvers import SolverConfig, get_solver
    for s in solvers:   # an unknown or ill-typed option: exit 2 naming it and the solver
        get_solver(s).options(SolverConfig(options=options))

    def progress(done, n, rec):
        if not args.quiet:
            res = rec.get("result") or {}
            sys.stderr.write(f"ftamp bench: {done}/{n} {rec['key']}: {rec['status']}"
                             f" {res.get('status', '')} {res.get('time_s', 0):.1f}s\n")
            sys.stderr.flush()

    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    recs = run_benchmark(problems, solvers, seeds, args.time_limit, args.store,
                         workers=args.workers, ray=args.ray, progress=progress,
                         trajectory=not args.no_trajectory, options=options,
                         nlp_workers=args.nlp_workers)
    tag = run_tag(options, args.nlp_workers)
    solvers = [s + tag for s in solvers]
    if problems and all(p in DIVERSE or p.startswith(("blocks_", "hanoi_", "push_")) for p in problems):
        # the Diverse-Planning problems: the thesis' ch. 4 table (time, Pose / Keyframes calls)
        table = format_diverse_table(recs, solvers)
    elif problems and not tag and set(problems) <= set(META_PROBLEMS):
        # the meta-solver's problems: the thesis' ch. 7 table, normalised, beside the thesis'
        table = format_meta_table(recs, [p for p in META_PROBLEMS if p in problems], solvers,
                                  args.time_limit, trajectory=not args.no_trajectory).rstrip()
    else:
        table = format_table(summarize(recs), solvers)
    sys.stdout.write(table + "\n")
    if args.table is not None:
        args.table.parent.mkdir(parents=True, exist_ok=True)
        args.table.write_text(table + "\n")
    if args.plots is not None:
        from ftamp.viz.bench_plots import plot_benchmark

        for path in plot_benchmark(summarize(recs), args.plots, solvers):
            if not args.quiet:
                sys.stderr.write(f"ftamp bench: wrote {path}\n")
    ok = sum(1 for r in recs if (r.get("result") or {}).get("solved"))
    return EXIT_SOLVED if ok == total else EXIT_NO_PLAN


def _cmd_dataset(args) -> int:
    from ftamp.learning.registry import DATASETS, dataset_spec

    if args.list:
        for name, spec in sorted(DATASETS.items()):
            params = " ".join(f"{k}={json.dumps(v)}" for k, v in spec.params.items())
            sys.stdout.write(f"  {name:<20s} {spec.description}\n"
                             f"  {'':<20s} signature {spec.signature}"
                             + (f"; --param {params}" if params else "") + "\n")
        return EXIT_SOLVED
    if not args.name:
        raise InputError("a dataset name is needed (see `ftamp dataset --list`)", field="NAME")
    spec = dataset_spec(args.name)
    if args.n is None or args.n < 1:
        raise InputError("must be a positive integer", field="--n", value=args.n,
                         has_value=True)
    if args.out is None:
        raise InputError("the dataset folder is needed", field="--out")
    if args.workers is not None and args.workers < 1:
        raise InputError("must be at least 1", field="--workers", value=args.workers)
    params = {}
    for item in args.param:
        key, sep, val = item.partition("=")
        if not sep or not key:
            raise InputError("expected KEY=VALUE", field="--param", value=item)
        if key not in spec.params:
            raise InputError(f"unknown parameter of dataset {spec.name!r} (known: "
                             f"{', '.join(sorted(spec.params)) or 'none'})", field="--param",
                             value=item)
        try:
            params[key] = json.loads(val)
        except ValueError:
            params[key] = val
    executor = None
    if args.ray:
        from ftamp.runner import RayExecutor, find_ray_cluster

        if args.ray != "local":
            try:
                find_ray_cluster(args.ray, hint="start one with `ray start --head` or use "
                                 "--ray local")
            except InputError as exc:
                raise InputError(exc.message, field="--ray", value=args.ray) from None
        executor = RayExecutor(None if args.ray == "local" else args.ray)
    from ftamp.learning.datasets import GenerationError, generate

    tty = sys.stderr.isatty()

    def progress(items, n, info):
        if args.quiet:
            return
        line = (f"ftamp dataset {spec.name}: {items}/{n} items, {info['rejected']} rejected, "
                f"{info['rate']:.2f} items/s, {info['wall_s']:.0f} s")
        sys.stderr.write(("\r" + line) if tty else line + "\n")
        sys.stderr.flush()

    try:
        m = generate(spec, args.n, args.out, seed=args.seed, params=params, executor=executor,
                     workers=args.workers, chunk=args.chunk, progress=progress)
    except GenerationError as exc:
        if tty and not args.quiet:
            sys.stderr.write("\n")
        _err(str(exc))
        return EXIT_NO_PLAN
    if tty and not args.quiet:
        sys.stderr.write("\n")
    if not args.quiet:
        sys.stdout.write(f"{args.out}: {m.items} items of {m.dataset} ({m.signature}), "
                         f"{m.rejected} rejected, {len(m.shards)} shards\n")
    return EXIT_SOLVED


def _cmd_train(args) -> int:
    from ftamp.learning.registry import MODELS, dataset_spec, model_spec

    if args.list:
        for name, spec in sorted(MODELS.items()):
            on = ", ".join(spec.datasets) or "any dataset"
            sys.stdout.write(f"  {name:<20s} {spec.description} (trains on {on})\n")
        return EXIT_SOLVED
    if not args.model:
        raise InputError("a model name is needed (see `ftamp train --list`)", field="MODEL")
    spec = model_spec(args.model)
    if args.data is None:
        raise InputError("the dataset folder is needed", field="--data")
    if args.out is None:
        raise InputError("the model file is needed", field="--out")
    if args.out.is_dir():
        raise InputError("is a folder; a model file path is needed", source=str(args.out),
                         field="--out")
    from ftamp.learning.datasets import open_dataset

    expect = tuple(dataset_spec(d).signature for d in spec.datasets) or None
    data = open_dataset(args.data, expect=expect)
    if len(data) == 0:
        raise InputError("the dataset has no items", source=str(args.data), field="--data")
    trainer = spec.resolve()

    def progress(info):
        if not args.quiet:
            sys.stderr.write(f"ftamp train {spec.name}: "
                             + " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                        for k, v in dict(info).items()) + "\n")
            sys.stderr.flush()

    args.out.parent.mkdir(parents=True, exist_ok=True)
    metrics = trainer(data, args.out, seed=args.seed, size=args.size, progress=progress)
    if args.json:
        sys.stdout.write(json.dumps({"model": spec.name, "out": str(args.out),
                                     "metrics": metrics}) + "\n")
    elif not args.quiet:
        sys.stdout.write(f"{args.out}: {spec.name} trained on {len(data)} items; "
                         + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                     for k, v in metrics.items()) + "\n")
    return EXIT_SOLVED


class _Terminated(BaseException):
    """SIGTERM, raised in the main thread by the handler that :func:`main` installs. Like
    KeyboardInterrupt it is no ``Exception``, so nothing on the way swallows it, and unwinding
    runs every ``finally`` and context manager there: Fast Downward's process group and the forked
    NLP workers are killed, the planners' scratch folders and a half-written ``--out`` removed,
    the benchmark's job workers killed (the records so far stay in its store)."""


#: after SIGTERM the clean-up gets this long; then the process exits anyway (its forked workers
#: and planner processes die with it: they asked the kernel for that, see ftamp.parallel)
_TERM_GRACE_S = 8.0
_TERM_MSG = ("terminated (SIGTERM): stopped the child processes and removed the temporary files "
             "(an --out folder is complete or untouched; ftamp bench resumes from its store)")
_term_timers: list[threading.Timer] = []


def _exit_now() -> None:
    _err(f"terminated (SIGTERM): the clean-up did not finish within {_TERM_GRACE_S:g} s; "
         f"exiting now")
    os._exit(EXIT_TERMINATED)


#: standard-library code that holds a lock an exception raised in its middle would leave held
#: (logging's module lock, released in an at-fork callback; threading's bookkeeping): a SIGTERM
#: that arrives there is handled 10 ms later instead (SIGALRM), up to _DEFER_MAX times in a row
#: (a wait inside threading's code then gets it after 0.2 s, as it would have at once)
_DEFER_IN = frozenset({logging.__file__, threading.__file__})
_DEFER_MAX = 20
#: SIGTERM in the current :func:`main`: one entry per time it came or was deferred
_term_requested: list[bool] = []


def _defer_sigterm() -> None:
    signal.signal(signal.SIGALRM, _on_sigterm)
    signal.setitimer(signal.ITIMER_REAL, 0.01)


def _on_sigterm(signum, frame) -> None:
    _term_requested.append(True)
    if frame is not None and frame.f_code.co_filename in _DEFER_IN \
            and len(_term_requested) <= _DEFER_MAX:
        _defer_sigterm()
        return
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a second SIGTERM must not cut the clean-up
    if not _term_timers:
        timer = threading.Timer(_TERM_GRACE_S, _exit_now)
        timer.daemon = True
        timer.start()
        _term_timers.append(timer)
    raise _Terminated()


def _unraisable(prev):
    """``sys.unraisablehook`` while :func:`main` runs: a _Terminated raised where Python cannot
    propagate it (an at-fork callback, a finaliser) is raised again 10 ms later, silently."""
    def hook(unraisable) -> None:
        if isinstance(unraisable.exc_value, _Terminated) \
                and threading.current_thread() is threading.main_thread():
            _defer_sigterm()
            return
        prev(unraisable)
    return hook


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module docstring). While it runs,
    SIGTERM stops the run cleanly and returns 143."""
    prev = prev_alarm = None
    prev_hook = sys.unraisablehook
    if threading.current_thread() is threading.main_thread():
        prev = signal.signal(signal.SIGTERM, _on_sigterm)
        prev_alarm = signal.getsignal(signal.SIGALRM)
        sys.unraisablehook = _unraisable(prev_hook)
    _term_requested.clear()
    try:
        code = _main(argv)
        if not _term_requested:
            return code
        # a _Terminated swallowed on the way, or a deferred one that came too late: the run
        # finished, but it was asked to stop
    except _Terminated:
        pass
    finally:
        if prev is not None:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGTERM, prev)
            signal.signal(signal.SIGALRM, prev_alarm if prev_alarm is not None else signal.SIG_DFL)
            sys.unraisablehook = prev_hook
    try:
        from ftamp.parallel import forget_pools
        forget_pools()
        _err(_TERM_MSG)
        return EXIT_TERMINATED
    finally:
        while _term_timers:
            _term_timers.pop().cancel()


def _output_failed(exc: BaseException) -> bool:
    from ftamp.api import OutputError

    return isinstance(exc, OutputError)


def _main(argv: list[str] | None = None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as exc:
        _err(str(exc).split("error: ", 1)[-1])
        return EXIT_BAD_INPUT
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    verbose = getattr(args, "verbose", False)
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING, stream=sys.stderr,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        if args.cmd == "solve":
            return _run_solve(args.problem, solver=args.solver, seed=args.seed,
                              time_limit=args.time_limit, trajectory=not args.no_trajectory,
                              out=args.out, as_json=args.json, quiet=args.quiet,
                              verbose=args.verbose, nlp_workers=args.nlp_workers,
                              options=_parse_options(args.option), plan=args.plan)
        if args.cmd == "demo":
            from ftamp import api

            return _run_solve(api.DEFAULT_PROBLEM, solver=None, seed=0, time_limit=100.0,
                              trajectory=True, out=args.out, as_json=args.json,
                              quiet=args.quiet, verbose=args.verbose)
        if args.cmd == "list":
            return _cmd_list(args)
        if args.cmd == "check":
            return _cmd_check(args)
        if args.cmd == "show":
            return _cmd_show(args)
        if args.cmd == "validate":
            return _cmd_validate(args)
        if args.cmd == "graph":
            return _cmd_graph(args)
        if args.cmd == "sample":
            return _cmd_sample(args)
        if args.cmd == "tree":
            return _cmd_tree(args)
        if args.cmd == "bench":
            return _cmd_bench(args)
        if args.cmd == "dataset":
            return _cmd_dataset(args)
        if args.cmd == "train":
            return _cmd_train(args)
        raise AssertionError(args.cmd)
    except InputError as exc:
        _err(str(exc))
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _err("interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_FAILED
    except Exception as exc:  # an internal error: say so, with the traceback for the bug report
        if _output_failed(exc):  # solution.json is written, the viewer or the pictures are not
            _err(str(exc))
            return EXIT_FAILED
        _err("internal error (please report it with the traceback below)")
        traceback.print_exc(file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
