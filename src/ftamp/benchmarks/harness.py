"""The benchmark harness: every (problem × solver × seed) as a job of the execution layer.

Each run is solved in its own process with a time limit, validated by the independent validator
(a run counts as solved only if it passes), and appended to a JSON-lines store as it finishes; an
interrupted run resumes without losing or duplicating results. The table puts ours beside the
thesis' numbers.

Job keys
--------
A job's key names every setting that changes its result, so that one store holds runs with other
settings side by side and a rerun with other settings never reports the old records::

    PROBLEM/SOLVER[+KEY=VALUE ...][+nlp_workers=N]/time_limit=T[+no_trajectory]/seed=S

for example ``lab_1/fnpp_trng/time_limit=100/seed=3`` or
``lab_2/mbts+soft_conflicts=2/time_limit=50+no_trajectory/seed=0``. ``PROBLEM`` is the name or
path as given; the solver options (``--option``) come sorted by name; ``+nlp_workers=N`` only when
N > 1 (it changes times); ``T`` is the time limit in seconds, written as short as it reads back
exactly (``100``, ``0.5``); ``+no_trajectory`` when trajectories are not optimised.

Stores written before the settings were part of the key hold ``PROBLEM/SOLVER[+...]/seed=S``.
They stay readable and their records keep those keys: such a record stands for a job only when
the settings it ran with (its ``kwargs``: time limit, trajectory, options, NLP workers) are the
job's own; otherwise the job runs again and its record gets the key above.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from pathlib import Path

from ftamp.errors import InputError

from ftamp.benchmarks.thesis import BASELINES_SOLVE, FNPP_TRNG, REAL_WORLD, TABLE_5, TABLE_5_SOLVERS, table_5

__all__ = ["run_one", "run_tag", "settings_tag", "job_key", "legacy_job_key", "make_jobs",
           "load_bench_problem", "run_benchmark", "summarize", "format_table"]


def load_bench_problem(problem: str):
    """A problem of the harness: a path ending in ``.yaml``/``.yml``/``.json`` or a built-in name.
    Raises :class:`~ftamp.errors.InputError` (a missing or malformed file, an unknown name)."""
    from ftamp.benchmarks import named_problem
    from ftamp.scene import load_problem

    if Path(problem).suffix in (".yaml", ".yml", ".json"):
        if not Path(problem).is_file():
            raise InputError("problem file not found", source=str(problem))
        return load_problem(Path(problem))
    return named_problem(problem)


def run_one(problem: str, solver: str, seed: int, time_limit: float, trajectory: bool = True,
            validate: bool = True, options: dict | None = None, nlp_workers: int = 1) -> dict:
    """Solve one problem (built-in name or path) — the job function of the harness.
    ``nlp_workers``: processes for an NLP's independent components (``SolverConfig.workers``)."""
    import time

    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.solvers import SolverConfig, get_solver

    prob = load_bench_problem(problem)
    dom = domain_from_problem(prob)
    t = time.perf_counter()
    sol = get_solver(solver).solve(dom, SolverConfig(time_limit=time_limit, seed=seed,
                                                     trajectory=trajectory, workers=int(nlp_workers),
                                                     options=dict(options or {})),
                                   problem_name=prob.name)
    wall = time.perf_counter() - t
    validated = None
    violations = []
    if validate and sol.solved:
        try:
            from ftamp.validate import validate_solution
        except ImportError:
            validated = None
        else:
            rep = validate_solution(dom, sol, workers=int(nlp_workers))
            validated = bool(rep.ok)
            violations = [str(v) for v in rep.violations[:5]]
    st = sol.stats
    return {"problem": prob.name, "solver": solver, "seed": seed, "status": sol.status,
            "solved": bool(sol.solved and validated is not False), "validated": validated,
            "violations": violations, "time_s": sol.time_s, "wall_s": wall,
            "plan_length": sol.plan_length, "plan": sol.plan, "nlp_count": st.get("nlp_calls", 0),
            "planner_calls": st.get("planner_calls", 0), "conflicts": len(sol.conflicts),
            "nlp_time": st.get("nlp_time", 0.0), "planner_time": st.get("planner_time", 0.0),
            "extraction_time": st.get("extraction_time", 0.0),
            "extraction_nlp_calls": st.get("extraction_nlp_calls", 0),
            "planner_fallbacks": st.get("planner_fallbacks", 0),
            "soft_retries": st.get("soft_retries", 0), "soft_released": st.get("soft_released", 0),
            "path_blocked": st.get("path_blocked", 0), "path_seeded": st.get("path_seeded", 0),
            "pose_nlp_calls": st.get("pose_nlp_calls"), "keyframe_nlp_calls": st.get("keyframe_nlp_calls")}


def run_tag(options: dict | None = None, nlp_workers: int = 1) -> str:
    """The suffix that tells runs with other settings apart in job keys and table columns:
    ``+key=value`` per option (sorted), ``+nlp_workers=N`` when N > 1 (it changes times)."""
    tag = "".join(f"+{k}={v}" for k, v in sorted((options or {}).items()))
    return tag + (f"+nlp_workers={int(nlp_workers)}" if nlp_workers > 1 else "")


def _short_float(x: float) -> str:
    """``x`` as short as it reads back exactly: ``100``, ``0.5``, ``12.25``."""
    x = float(x)
    g = f"{x:g}"
    return g if float(g) == x else repr(x)


def settings_tag(time_limit: float, trajectory: bool = True) -> str:
    """The part of a job key that names the run settings: ``time_limit=T[+no_trajectory]``."""
    return f"time_limit={_short_float(time_limit)}" + ("" if trajectory else "+no_trajectory")


def job_key(problem: str, solver: str, seed: int, time_limit: float, trajectory: bool = True,
            options: dict | None = None, nlp_workers: int = 1) -> str:
    """The key of a job (the module docstring gives its format)."""
    return (f"{problem}/{solver}{run_tag(options, nlp_workers)}/"
            f"{settings_tag(time_limit, trajectory)}/seed={seed}")


def legacy_job_key(kwargs: dict) -> str:
    """The key that a job with these ``kwargs`` had before the settings were part of it:
    ``problem/solver[+options][+nlp_workers=N]/seed=S``."""
    return (f"{kwargs['problem']}/{kwargs['solver']}"
            f"{run_tag(kwargs.get('options'), kwargs.get('nlp_workers', 1))}/seed={kwargs['seed']}")


def _check_settings(seeds, time_limit, nlp_workers) -> list[int]:
    if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) \
            or not math.isfinite(time_limit) or time_limit <= 0:
        raise InputError("the time limit must be a positive number of seconds",
                         field="time_limit", value=time_limit, has_value=True)
    seeds = list(seeds)
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise InputError("seeds must be integers >= 0", field="seeds", value=s,
                             has_value=True)
    if isinstance(nlp_workers, bool) or not isinstance(nlp_workers, int) or nlp_workers < 1:
        raise InputError("must be an integer >= 1", field="nlp_workers", value=nlp_workers,
                         has_value=True)
    return seeds


def make_jobs(problems, solvers, seeds, time_limit: float, trajectory: bool = True,
              options: dict | None = None, nlp_workers: int = 1):
    """One job per (problem, solver, seed), keyed by :func:`job_key`: the settings (options,
    ``nlp_workers`` > 1, time limit, trajectory) are part of the key, so runs with other settings
    never mix in one store. Raises :class:`~ftamp.errors.InputError` for a time limit that is not
    positive, a negative or non-integer seed or ``nlp_workers`` < 1."""
    from ftamp.runner import Job

    seeds = _check_settings(seeds, time_limit, nlp_workers)
    opt = dict(options or {})
    trajectory = bool(trajectory)
    jobs = []
    for p in problems:
        for s in solvers:
            for seed in seeds:
                kw = {"problem": p, "solver": s, "seed": seed, "time_limit": time_limit,
                      "trajectory": trajectory}
                if opt:
                    kw["options"] = opt
                if nlp_workers > 1:
                    kw["nlp_workers"] = int(nlp_workers)
                jobs.append(Job(job_key(p, s, seed, time_limit, trajectory, opt, nlp_workers),
                                "ftamp.benchmarks.harness:run_one", kw,
                                timeout_s=time_limit * 1.5 + 60))
    return jobs


def _legacy_records(jobs, store) -> dict:
    """{job key: record} for the jobs that a record of an older store (legacy key, see the
    module docstring) stands for: same function and the same kwargs, settings included."""
    found = {}
    for j in jobs:
        if j.key in store:
            continue
        rec = store.get(legacy_job_key(j.kwargs))
        if rec is not None and rec.get("fn") == j.fn and rec.get("kwargs") == j.kwargs:
            found[j.key] = rec
    return found


def run_benchmark(problems, solvers, seeds, time_limit: float, store: str | Path, *,
                  workers: int = 2, ray: str | None = None, progress=None, trajectory: bool = True,
                  options: dict | None = None, nlp_workers: int = 1):
    """Run (resuming from ``store``) and return the records of these jobs (a record of an older
    store stands for a job whose settings it has, see the module docstring). Bad settings and a
    Ray cluster that is not there raise :class:`~ftamp.errors.InputError` before the store is
    opened (or created)."""
    from ftamp.runner import LocalPool, RayExecutor, ResultStore, find_ray_cluster, run_jobs

    jobs = make_jobs(problems, solvers, seeds, time_limit, trajectory, options, nlp_workers)
    env = {"OPENBLAS_NUM_THREADS": "1"}  # one BLAS thread per run (see ftamp.cli)
    if ray:
        if ray != "local":
            find_ray_cluster(ray)
        ex = RayExecutor(None if ray == "local" else ray, env=env)
    else:
        ex = LocalPool(workers=workers, env=env)
    store = Path(store)
    store.parent.mkdir(parents=True, exist_ok=True)
    with ResultStore(store) as st:
        legacy = _legacy_records(jobs, st)
        todo = [j for j in jobs if j.key not in legacy]
        wrapped = None
        if progress is not None:
            def wrapped(done, n, rec):
                progress(done + len(legacy), n + len(legacy), rec)
        run_jobs(todo, st, ex, progress=wrapped)
        keys = {j.key for j in todo} | {r["key"] for r in legacy.values()}
        return [r for r in st.records() if r["key"] in keys]


def _grouped(records) -> dict:
    """{(problem, solver[+options]): [result, ...]}; a job that did not finish counts as an
    unsolved run."""
    groups = defaultdict(list)
    for r in records:
        kw = r["kwargs"]
        s = kw["solver"] + run_tag(kw.get("options"), kw.get("nlp_workers", 1))
        groups[(kw["problem"], s)].append((r.get("result") or {}) if r.get("status") == "ok"
                                         else {"solved": False})
    return groups


def summarize(records) -> dict:
    """{(problem, solver): {runs, solved, rate, mean/std time, mean/std nlps, median time}}"""
    out = {}
    for key, rs in _grouped(records).items():
        ok = [x for x in rs if x.get("solved")]
        times = [x["time_s"] for x in ok]
        nlps = [x["nlp_count"] for x in ok]
        lens = [x["plan_length"] for x in ok]
        out[key] = {
            "runs": len(rs), "solved": len(ok), "rate": len(ok) / max(1, len(rs)),
            "time_mean": statistics.mean(times) if times else None,
            "time_std": statistics.pstdev(times) if len(times) > 1 else 0.0 if times else None,
            "nlp_mean": statistics.mean(nlps) if nlps else None,
            "nlp_std": statistics.pstdev(nlps) if len(nlps) > 1 else 0.0 if nlps else None,
            "plan_length_min": min(lens) if lens else None,
        }
    return out


def _f(x, d=1):
    return "–" if x is None else f"{x:.{d}f}"


def format_table(summary: dict, solvers, reference: str = "fnpp_trng") -> str:
    """Markdown: per problem, per solver: success, time mean±std, NLPs mean±std; the thesis'
    FNPP_trng time/NLPs/N0/N beside; ratios of baselines' mean time to the reference solver; for
    the thesis' other solvers (One-way, MBTS, FNPP_t/tr/trn) its own cell, "thesis s [NLPs]"."""
    problems = sorted({p for p, _ in summary}, key=lambda n: (n.rstrip("0123456789"), len(n), n))
    head = "| problem | thesis FNPP_trng s [NLPs] | thesis N0/N | " + " | ".join(
        f"{s}: solved, s, NLPs" for s in solvers) + " | N found |"
    lines = [head, "|" + "---|" * (3 + len(solvers) + 1)]
    for p in problems:
        th = FNPP_TRNG.get(p)
        tcol = f"{th[0]} [{th[1]}]" if th else (f"{REAL_WORLD[p]}" if p in REAL_WORLD else "–")
        ncol = f"{th[2]}/{th[3]}" if th else "–"
        cells = []
        nfound = None
        for s in solvers:
            d = summary.get((p, s))
            if d is None:
                cells.append("–")
                continue
            if d["plan_length_min"] is not None:
                nfound = d["plan_length_min"] if nfound is None else min(nfound, d["plan_length_min"])
            cell = f"{d['solved']}/{d['runs']}, {_f(d['time_mean'])}±{_f(d['time_std'])}, " \
                   f"{_f(d['nlp_mean'], 0)}±{_f(d['nlp_std'], 0)}"
            if s != reference and (p, reference) in summary and d["time_mean"] and summary[(p, reference)]["time_mean"]:
                cell += f" (×{d['time_mean'] / summary[(p, reference)]['time_mean']:.1f})"
            if s != "fnpp_trng" and p in TABLE_5 and s in TABLE_5_SOLVERS:
                th5 = table_5(p, s)   # the thesis' own cell for this solver (fnpp_trng: column 2)
                cell += " · thesis " + ("fails" if th5 is None else f"{th5[0]} [{th5[1]:.0f}]")
            cells.append(cell)
        base = "" if p not in FNPP_TRNG else (" (baselines solve)" if p in BASELINES_SOLVE else "")
        lines.append(f"| {p}{base} | {tcol} | {ncol} | " + " | ".join(cells) + f" | {nfound if nfound is not None else '–'} |")
    return "\n".join(lines)


def format_diverse_table(records, solvers) -> str:
    """Markdown for the Diverse-Planning problems (thesis ch. 4): per problem, the thesis' time
    [Pose-NLP / Keyframes-NLP calls] of N=4 meta and MBTS-0, and per solver ours: solved/runs,
    mean time, mean Pose / Keyframes calls (diverse solvers) or NLPs (others)."""
    from ftamp.benchmarks.thesis import DIVERSE, DIVERSE_SOLVERS

    groups = _grouped(records)
    problems = sorted({p for p, _ in groups}, key=lambda n: (n.rstrip("0123456789_"),
                                                             int(n.rsplit("_", 1)[-1])))

    def th(p, s):
        row = DIVERSE.get(p)
        if row is None:
            return "not in the thesis"
        c = row[DIVERSE_SOLVERS.index(s)]
        return "unsolved" if c is None else f"{c[0]} [{c[1]}/{c[2]}]"

    head = ("| problem | thesis N=4 meta s [pose/key] | thesis MBTS-0 | " +
            " | ".join(f"{s}: solved, s, calls" for s in solvers) + " |")
    lines = [head, "|" + "---|" * (3 + len(solvers))]
    for p in problems:
        cells = []
        for s in solvers:
            rs = groups.get((p, s))
            if not rs:
                cells.append("–")
                continue
            ok = [x for x in rs if x.get("solved")]
            if not ok:
                cells.append(f"0/{len(rs)}")
                continue
            t = statistics.mean(x["time_s"] for x in ok)
            if ok[0].get("pose_nlp_calls") is not None:
                calls = (f"[{statistics.mean(x['pose_nlp_calls'] for x in ok):.1f}/"
                         f"{statistics.mean(x['keyframe_nlp_calls'] for x in ok):.1f}]")
            else:
                calls = f"[{statistics.mean(x['nlp_count'] for x in ok):.0f} NLPs]"
            cells.append(f"{len(ok)}/{len(rs)}, {t:.1f} {calls}")
        lines.append(f"| {p} | {th(p, 'diverse_n4_meta')} | {th(p, 'mbts_0')} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
