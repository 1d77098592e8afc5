"""The small Python API of ftamp: load a problem, solve it, look at the result.

>>> import ftamp.api as ft
>>> problem = ft.load("pick_place")                       # a built-in name or a file
>>> sol = ft.solve(problem, seed=0, out="out/pick_place")  # doctest: +SKIP
>>> sol.status, sol.plan                                   # doctest: +SKIP
('solved', ['pick B Q B_init', 'place B Q red_table'])

:func:`solve` with ``out`` writes ``solution.json``, ``summary.txt``, one PNG per keyframe
(``keyframe_00.png``, ...) and ``viewer.html`` (:mod:`ftamp.viz.viewer`) into that folder,
atomically: everything is written into a temporary folder next to it and renamed into place at
the end, so an error leaves no half-written output behind.

The library never prints; progress goes to the ``progress`` callback (dicts such as
``{"event": "nlp", "elapsed": ..., "limit": ...}``) and to :mod:`logging`.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ftamp.errors import FtampError, InputError, UnknownNameError
from ftamp.scene.problem import Problem
from ftamp.solution import Solution, SolveStatus, file_sha256

__all__ = ["DEFAULT_PROBLEM", "Solution", "SolveStatus", "check", "default_solver", "load",
           "solution_problem", "explain", "draw_explanation", "sample", "SampleRun",
           "load_solution", "OutputError", "render", "save_solution", "summary_text", "snapshots", "solve", "validate", "validator_available",
           "write_outputs"]

log = logging.getLogger(__name__)

#: the problem ``ftamp demo`` solves
DEFAULT_PROBLEM = "pick_place"


def default_solver() -> str:
    """``fnpp_trng`` (the thesis' main planner) when it is registered, else ``single_plan``."""
    from ftamp.solvers import solver_names

    names = solver_names()
    return "fnpp_trng" if "fnpp_trng" in names else "single_plan"


def load(problem: str | os.PathLike | Problem) -> Problem:
    """A problem by built-in name (``ftamp list``: the shipped files and the generated
    scalability families ``tower_N``, ``cluttered_N``) or from a YAML/JSON file.

    Raises :class:`~ftamp.errors.ProblemFileError` (malformed file, naming file, field, value) or
    :class:`~ftamp.errors.UnknownNameError` (neither a file nor a built-in name).
    """
    from ftamp.benchmarks import named_problem, problem_names
    from ftamp.scene import load_problem

    if isinstance(problem, Problem):
        return problem
    if not isinstance(problem, (str, os.PathLike)):
        raise InputError("problem must be a name, a path or a Problem", field="problem",
                         value=type(problem).__name__)
    p = Path(problem)
    if p.is_file():
        return load_problem(p)
    name = str(problem)
    if name in problem_names():
        return named_problem(name)
    if p.suffix.lower() in (".yaml", ".yml", ".json") or os.sep in name:
        raise InputError("problem file not found", source=str(p))
    raise UnknownNameError(f"neither a problem file nor a built-in problem (built-in: "
                           f"{', '.join(problem_names())})", field="problem", value=name)


def check(problem: str | os.PathLike | Problem):
    """Check a problem's initial state (what ``ftamp check`` prints, and what :func:`solve`
    refuses before any search): objects closer than the collision margin to each other or to a
    surface or obstacle they do not rest on, robots (their collision meshes at ``q_init``) too
    close to a table, an object or another robot, ``q_init`` outside the joint limits. Returns an
    :class:`~ftamp.validate.initial_state.InitialStateReport` (``.ok``, ``.findings``, one line
    each); a file that cannot be loaded raises :class:`~ftamp.errors.InputError` as
    :func:`load` does."""
    from ftamp.validate.initial_state import inspect_initial_state

    return inspect_initial_state(load(problem))


def _domain(problem):
    from ftamp.viz.viewer import as_domain

    return as_domain(problem)


def _check_out(out: Path, field: str = "out") -> None:
    """Raise :class:`~ftamp.errors.InputError` (naming ``field`` and the path) unless ``out`` can
    become the output folder: it is a folder or does not exist, and the nearest of its parents
    that exists is a folder this process can create entries in (the missing ones are made, the
    output is renamed into place there). Checked before solving, so a bad ``--out`` costs no
    solve."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError("output path exists and is not a folder", field=field, value=str(out))
    anc = out.absolute().parent
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise InputError(f"cannot create the output folder: {anc} is a file, not a folder",
                         field=field, value=str(out))
    if not os.access(anc, os.W_OK | os.X_OK):
        raise InputError(f"cannot create the output folder: {anc} is not writable",
                         field=field, value=str(out))


class OutputError(FtampError):
    """:func:`write_outputs` wrote ``solution.json`` and ``summary.txt`` into ``out`` but not
    every optional output (the viewer, the keyframe pictures). ``failed`` maps each missing
    output to its error; ``solution`` is the solution that was written."""

    def __init__(self, out: Path, failed: dict[str, str], solution: Solution | None = None):
        self.out = Path(out)
        self.failed = dict(failed)
        self.solution = solution
        what = "; ".join(f"{name} ({err})" for name, err in self.failed.items())
        super().__init__(f"{self.out}: not written: {what}; solution.json and summary.txt "
                         f"were written")


def solve(problem: str | os.PathLike | Problem, solver: str | None = None, seed: int = 0,
          time_limit: float = 100.0, trajectory: bool = True,
          progress: Callable[[dict], None] | None = None, out: str | os.PathLike | None = None,
          plan: Sequence[str] | None = None, **config: Any) -> Solution:
    """Solve a problem and return its :class:`~ftamp.solution.Solution`.

    ``solver``: a name of :func:`ftamp.solvers.solver_names` (default :func:`default_solver`);
    ``plan``: solve this task plan alone instead (actions as in ``Solution.plan``; a plan that
    does not apply is bad input): its motion, or — status ``no_plan`` — its minimal infeasible
    subgraph in ``solution.conflicts[0]`` and in words in ``solution.message`` (see
    :func:`explain`);
    ``trajectory=False`` stops at feasible keyframes (faster); further keyword arguments go to
    :class:`~ftamp.solvers.SolverConfig` (``waypoints``, ``restarts``, ...). Not finding a plan is
    a status of the result, not an exception; bad input (problem, solver name, config, ``out``
    that is a file) raises :class:`~ftamp.errors.InputError` *before* anything is solved or
    written. ``out``: write every output file into that folder (see the module docstring).
    """
    from ftamp.solvers import SolverConfig, get_solver

    prob = load(problem)
    check(prob).raise_for_findings()   # an infeasible initial state is bad input: InputError
    if plan is not None:
        from ftamp.solvers.given_plan import GivenPlanSolver

        if solver is not None:
            raise InputError("give a plan or a solver, not both", field="solver", value=solver)
        if isinstance(plan, str):
            plan = [a for a in plan.split(";") if a.strip()]
        slv = GivenPlanSolver(plan)
    else:
        slv = get_solver(solver or default_solver())
    if not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise InputError("time limit must be a positive number of seconds", field="time_limit",
                         value=time_limit)
    try:
        cfg = SolverConfig(time_limit=float(time_limit), seed=int(seed), trajectory=bool(trajectory),
                           **config)
    except TypeError as exc:
        raise InputError(f"unknown solver setting: {exc}", field="config",
                         value=sorted(config)) from None
    slv.options(cfg)   # an unknown or ill-typed option fails here, before solving
    out_path = Path(out) if out is not None else None
    if out_path is not None:
        _check_out(out_path)
    domain = _domain(prob)
    # (a given plan that does not apply raises InputError before any NLP: GivenPlanSolver)
    sol = slv.solve(domain, cfg, progress=progress, problem_name=prob.name)
    sol = dataclasses.replace(
        sol, problem_data=prob.to_dict(),
        problem_file=str(Path(prob.source).resolve()) if prob.source else None,
        problem_sha256=file_sha256(prob.source) if prob.source else None)
    if out_path is not None:
        write_outputs(prob, sol, out_path, domain=domain)
    return sol


def explain(problem: str | os.PathLike | Problem, plan: Sequence[str] | str, *, seed: int = 0,
            time_limit: float = 100.0, picture: str | os.PathLike | None = None):
    """Why ``plan`` cannot be done: its minimal infeasible subgraph as an
    :class:`~ftamp.solvers.given_plan.Explanation` (``.text()`` in words), or None when its
    keyframes are feasible. ``picture``: also draw the plan's factor graph there (``.svg``,
    ``.png``, ``.pdf``) with the conflict in red. A plan that does not apply to the problem is
    bad input (:class:`InputError` naming the action)."""
    from ftamp.solvers.given_plan import explanation_of

    prob = load(problem)
    sol = solve(prob, seed=seed, time_limit=time_limit, trajectory=False, plan=plan)
    if sol.solved or not sol.conflicts:
        return None
    domain = _domain(prob)
    why = explanation_of(domain, sol.plan, sol.conflicts[0])
    if picture is not None:
        draw_explanation(domain, why, picture)
    return why


def draw_explanation(domain_or_problem, explanation, path: str | os.PathLike) -> Path:
    """The plan's keyframe factor graph with the explanation's factors in red."""
    from ftamp.pntc.builder import build_graph
    from ftamp.viz.graph_draw import draw_factor_graph

    domain = _domain(domain_or_problem)
    g = build_graph(domain, list(explanation.plan))
    names = set(explanation.factors)
    return draw_factor_graph(g, path, highlight_factors=[f for f in g.nlp.factors if f.name in names],
                             title="; ".join(explanation.plan)).path


@dataclasses.dataclass(frozen=True)
class SampleRun:
    """What :func:`sample` produced: the plan sampled, one :class:`Solution` (keyframes) per
    valid sample, each checked by the independent validator, and the run's figures."""

    plan: tuple[str, ...]
    solutions: tuple[Solution, ...]
    validated: int            #: samples the validator accepted (every one, or a bug)
    samples_per_s: float      #: valid samples per second, the policy's overhead included
    coverage: float           #: occupied cells over all variables (projected coverage)
    rollouts: int
    wall_s: float
    #: this run's tree (Tree-warm for the next problem of the family: ``.save(path)``), or
    #: None when no plan was sampled
    tree: object = dataclasses.field(default=None, repr=False, compare=False)

    @property
    def status(self) -> str:
        return "sampled" if self.solutions else "no_samples"

    def to_dict(self) -> dict:
        return {"status": self.status, "plan": list(self.plan), "n_samples": len(self.solutions),
                "samples_per_s": round(self.samples_per_s, 4), "coverage": self.coverage,
                "validated": self.validated, "rollouts": self.rollouts,
                "wall_s": round(self.wall_s, 3)}


def sample(problem: str | os.PathLike | Problem, plan: Sequence[str] | str | None = None, *,
           n: int = 100, time_limit: float = 60.0, seed: int = 0,
           warm_start: str | os.PathLike | None = None,
           progress: Callable[[dict], None] | None = None) -> SampleRun:
    """Many diverse keyframe solutions of one plan's factored NLP (thesis ch. 6: MCTS over
    assignment orders, :mod:`ftamp.sampling`), up to ``n`` within ``time_limit`` seconds.
    ``plan``: the task plan (default: the problem file's fixed ``plan``, else the first plan
    the Factored-NLP Planner solves, keyframes only). ``warm_start``: a Tree-warm file of the
    problem's family (Tree-warm; the run's own tree is :attr:`SampleRun.tree`). Every sample is
    checked by the validator. A plan that does not apply, ``n`` ≤ 0, a time limit ≤ 0 or a
    warm-start file of another graph is bad input; no valid sample within the budget is a
    result (no samples)."""
    from ftamp.pntc.builder import build_graph
    from ftamp.sampling import (GenerateConfig, SamplingProblem, UCTPolicy, WarmStart,
                                generate_solutions)
    from ftamp.sampling.transitions import SamplerConfig
    from ftamp.sampling.coverage import cell_sizes, projected_coverage
    from ftamp.solution import solution_from_values
    from ftamp.solvers.given_plan import check_plan
    from ftamp.validate import validate_solution

    if isinstance(n, bool) or not isinstance(n, int) or n <= 0:
        raise InputError("the number of samples must be a positive integer", field="n", value=n,
                         has_value=True)
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) \
            or not 0 < time_limit < float("inf"):
        raise InputError("the time limit must be a positive, finite number of seconds",
                         field="time_limit", value=time_limit, has_value=True)
    prob = load(problem)
    domain = _domain(prob)
    from_file = plan is None and bool(prob.plan)
    if from_file:
        plan = list(prob.plan)
    if warm_start is not None and not Path(warm_start).is_file():
        raise InputError("warm-start file not found", source=str(warm_start), field="warm_start",
                         value=str(warm_start))
    if plan is None:
        found = solve(prob, seed=seed, time_limit=time_limit, trajectory=False)
        if not found.solved:
            return SampleRun((), (), 0, 0.0, 0.0, 0, found.time_s)
        plan = found.plan
    if isinstance(plan, str):
        plan = [a for a in plan.split(";") if a.strip()]
    try:
        plan = check_plan(domain, plan)
    except InputError as e:
        if not from_file:
            raise
        raise InputError(f"the problem's fixed plan: {e.message}", source=prob.source,
                         field=e.field, value=e.value) from None
    sp = SamplingProblem.from_plan(domain, list(plan), name=prob.name)
    sampler = SamplerConfig().with_overrides(prob.settings.sampling_evaluations,
                                             prob.settings.sampling_init)
    policy = UCTPolicy(warm_start=None if warm_start is None else
                       WarmStart.load(warm_start, sp.structure))
    res = generate_solutions(sp, policy, GenerateConfig(budget_s=float(time_limit),
                                                        max_samples=n, sampler=sampler),
                             seed=seed, progress=progress)
    graph = build_graph(domain, list(plan))
    sols, ok = [], 0
    for smp in res.samples:
        sol = solution_from_values(graph, smp.full, problem=prob.name, solver="mcts_sampler",
                                   seed=seed, plan=list(plan))
        sol = dataclasses.replace(sol, problem_data=prob.to_dict(),
                                  problem_sha256=file_sha256(prob.source) if prob.source else None)
        ok += bool(validate_solution(domain, sol).ok)
        sols.append(sol)
    cov = projected_coverage([s.full for s in res.samples], cell_sizes(sp.nlp))
    return SampleRun(tuple(plan), tuple(sols), ok, res.samples_per_s,
                     float(sum(cov.values())), res.rollouts, res.wall_s,
                     policy.export(f"{prob.name}/seed{seed}"))


def solution_problem(solution: Solution, problem: str | os.PathLike | Problem | None = None
                     ) -> Problem:
    """The problem a solution belongs to: ``problem`` when given (a file or built-in whose
    SHA-256 must match the one the solution records), else the problem embedded in the
    solution, else its problem file (if unchanged). Raises :class:`InputError` when the given
    or recorded file differs from the one solved, or when nothing identifies the problem."""
    from ftamp.benchmarks import named_problem, problem_names
    from ftamp.scene.loader import problem_from_dict

    want = solution.problem_sha256
    if problem is not None:
        prob = load(problem)
        have = file_sha256(prob.source) if prob.source else None
        if want and have and have != want and not isinstance(problem, Problem):
            raise InputError(f"the problem differs from the one this solution was solved for "
                             f"(sha256 {have[:12]}… against {want[:12]}…)", field="problem",
                             value=str(problem))
        return prob
    if solution.problem_data is not None:
        base = Path(solution.problem_file).parent if solution.problem_file else None
        return problem_from_dict(solution.problem_data, source=solution.problem_file,
                                 base_dir=None if base is None else str(base))
    if solution.problem_file and Path(solution.problem_file).is_file():
        if want and file_sha256(solution.problem_file) != want:
            raise InputError("the problem file changed since this solution was solved; pass "
                             "the problem explicitly", field="problem_file",
                             value=solution.problem_file)
        return load(solution.problem_file)
    if solution.problem in problem_names():
        prob = named_problem(solution.problem)
        if not want or (prob.source and file_sha256(prob.source) == want):
            return prob
    raise InputError("this solution names a problem that cannot be found (and embeds none); "
                     "pass the problem file", field="problem", value=solution.problem)


def snapshots(domain_or_problem, solution: Solution, *, trajectory: bool = False,
              interpolate: int = 0) -> list:
    """:class:`~ftamp.viz.snapshot.SceneSnapshot` of a solution: one per keyframe and, with
    ``trajectory=True``, one per trajectory waypoint in between (or ``interpolate`` joint-space
    interpolations when the solution has no trajectories). Held objects move with the gripper
    (their pose relative to the gripper is taken from the solution's world poses and forward
    kinematics at the keyframe where they are held). Labels name the plan step."""
    from ftamp.viz.viewer import solution_frames

    if isinstance(domain_or_problem, (str, os.PathLike)):
        domain_or_problem = load(domain_or_problem)
    return [f.snapshot for f in solution_frames(domain_or_problem, solution,
                                                trajectory=trajectory, interpolate=interpolate)]


def render(solution: Solution, problem, out_dir: str | os.PathLike, *, width: int = 640,
           height: int = 480) -> list[Path]:
    """One PNG per keyframe (``keyframe_00.png``, ...) into ``out_dir``; returns the paths.
    Raises :class:`~ftamp.viz.render.OffscreenGLError` when no offscreen OpenGL works."""
    from ftamp.viz.render import render_png

    snaps = snapshots(load(problem) if isinstance(problem, (str, os.PathLike)) else problem,
                      solution, trajectory=False)
    out_dir = Path(out_dir)
    return render_png(snaps, [out_dir / f"keyframe_{k:02d}.png" for k in range(len(snaps))],
                      width=width, height=height)


def save_solution(solution: Solution, path: str | os.PathLike) -> Path:
    """Write ``solution`` as JSON (atomically)."""
    return solution.save(path)


def load_solution(path: str | os.PathLike) -> Solution:
    """Read a solution file; raises :class:`~ftamp.errors.InputError` naming what is wrong."""
    return Solution.load(path)


# ---------------------------------------------------------------------------------------------
# validation (the independent validator lives in ftamp.validate)

def validator_available() -> bool:
    """Whether :mod:`ftamp.validate` can be imported in this installation."""
    try:
        from ftamp.validate import validate_solution  # noqa: F401
    except ImportError:
        return False
    return True


def validate(problem, solution: Solution, *, workers: int = 1):
    """Run the independent validator; returns its report (``.ok``, ``.violations``).
    ``workers`` > 1 checks the trajectory phases in forked processes (the same report).
    Raises :class:`ImportError` when :mod:`ftamp.validate` is not available."""
    from ftamp.validate import validate_solution

    return validate_solution(_domain(load(problem) if not hasattr(problem, "world") else problem),
                             solution, workers=workers)


# ---------------------------------------------------------------------------------------------
# output folder

def summary_text(solution: Solution, *, validated: bool | None = None,
                 pictures: str = "") -> str:
    """A human-readable summary of a solution (what ``summary.txt`` holds)."""
    s = solution
    st = s.stats or {}
    lines = [
        f"problem:    {s.problem}" + (f"  ({s.problem_file})" if s.problem_file else ""),
        f"solver:     {s.solver}   seed: {s.seed}",
        f"status:     {s.status}" + (f"  ({s.message})" if s.message else ""),
        f"time:       {s.time_s:.2f} s",
        f"NLPs:       {st.get('nlp_calls', 0)} solved ({st.get('nlp_feasible', 0)} feasible), "
        f"plans tried: {st.get('plans_tried', 0)}",
        "validated:  " + ("not available" if validated is None else ("yes" if validated else "NO")),
        f"plan ({len(s.plan)} actions):",
    ]
    lines += [f"  {i + 1:2d}. {a}" for i, a in enumerate(s.plan)] or ["  (none)"]
    if s.keyframes:
        lines.append(f"keyframes:  {len(s.keyframes)}; trajectories: {len(s.trajectories)} phases")
    if pictures:
        lines.append(f"pictures:   {pictures}")
    return "\n".join(lines) + "\n"


def write_outputs(problem, solution: Solution, out: str | os.PathLike, *, domain=None,
                  validated: bool | None | str = "auto") -> Path:
    """Write ``solution.json``, ``summary.txt``, keyframe PNGs and ``viewer.html`` into ``out``
    atomically (temporary folder next to it, then rename; an existing folder is replaced).
    Without an offscreen OpenGL backend the PNGs are left out (said in ``summary.txt``).
    ``validated``: the validator's verdict for the summary; ``"auto"`` runs the validator when
    it is available (None: not available).

    The viewer and the pictures are optional outputs: one that fails (a missing package, a
    renderer that crashes) does not cost the others. ``solution.json`` and ``summary.txt``
    (which names what failed) are still put in place, a warning is logged and
    :class:`OutputError` is raised afterwards, naming the failed outputs. An interruption
    (Ctrl-C, SIGTERM) or a failure of ``solution.json`` itself leaves no ``.<out>.tmp-*``
    folder and the previous ``out`` untouched. ``out`` that cannot be a folder (a file, a path
    under a file, an unwritable parent) raises :class:`~ftamp.errors.InputError` first."""
    out = Path(out)
    _check_out(out)
    prob = load(problem)
    domain = domain or _domain(prob)
    if validated == "auto":
        validated = bool(validate(domain, solution).ok) if validator_available() and \
            solution.keyframes else None
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.tmp-"))
    failed: dict[str, str] = {}
    old = None
    try:
        solution.save(tmp / "solution.json")
        pictures = ""
        if solution.keyframes:
            try:
                from ftamp.viz.render import OffscreenGLError

                try:
                    paths = render(solution, domain, tmp)
                    pictures = ", ".join(p.name for p in paths)
                except OffscreenGLError as exc:
                    log.warning("keyframe pictures not rendered: %s", exc)
                    pictures = f"not rendered (no offscreen OpenGL: {exc})"
            except Exception as exc:  # noqa: BLE001 - an optional output
                failed["keyframe pictures"] = f"{type(exc).__name__}: {exc}"
                for p in tmp.glob("keyframe_*.png"):
                    p.unlink()
                pictures = f"NOT WRITTEN ({failed['keyframe pictures']})"
        try:
            from ftamp.viz.viewer import write_viewer

            write_viewer(domain, solution, tmp / "viewer.html")
        except Exception as exc:  # noqa: BLE001 - an optional output
            failed["viewer.html"] = f"{type(exc).__name__}: {exc}"
            (tmp / "viewer.html").unlink(missing_ok=True)
        text = summary_text(solution, validated=validated, pictures=pictures)
        text += "".join(f"NOT WRITTEN: {name}: {err}\n" for name, err in failed.items())
        (tmp / "summary.txt").write_text(text)
        if out.exists():
            old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old-"))
            os.replace(out, old / "x")
        os.replace(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        if old is not None and (old / "x").exists() and not out.exists():
            os.replace(old / "x", out)   # interrupted between the two renames: put it back
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        raise
    if failed:
        for name, err in failed.items():
            log.warning("%s: %s not written: %s", out, name, err)
        raise OutputError(out, failed, solution)
    return out
