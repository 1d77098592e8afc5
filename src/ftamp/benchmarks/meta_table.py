"""The meta-solver's table (thesis ch. 7, Table "meta solver results") from benchmark records:
the 7 problems × the meta policies (and ``fnpp_trng``, ``meta_conflicts`` beside them), Q1 /
median / Q3 normalised per problem by the best median of Opt, Sampling and Meta, beside the
thesis' numbers. ``bench/meta_table.py`` runs the cells and prints it; ``ftamp bench --table``
prints it when every problem is one of the seven.

* compute = time in numeric expansions, as in the thesis ("we consider only the compute time
  spent in the Numeric_Expansion operations"): the record's ``nlp_time`` (seconds in NLP
  solves; a numeric expansion of the meta policies is one NLP, and FNPP's and
  ``meta_conflicts``' measure is the time of all their NLPs, conflict extraction included);
* the number of numeric expansions (``nlp_count``) and the wall time of the run (``time_s``).

A run that is not solved (and validated) within the time limit counts as infinitely expensive
(it sorts last; a quartile that falls on it is ``inf``). Marks as in the thesis' colours:
``**x**`` the best of the three policies in that column, ``x!`` worse than 1.5 × that best.
Summary: the mean over the problems of each column (the thesis' summary row).
"""

from __future__ import annotations

import math

__all__ = ["PROBLEMS", "SOLVERS", "POLICIES", "LABEL", "THESIS", "THESIS_SUMMARY",
           "format_meta_table", "runs_by_cell", "quantile"]

PROBLEMS = ["meta_handover", "meta_small", "meta_cluttered", "meta_stack", "meta_occupied",
            "meta_transfer", "meta_transfer_obs"]          # the thesis' row order
SOLVERS = ["meta_opt", "meta_sampling", "meta", "fnpp_trng"]
POLICIES = ["meta_opt", "meta_sampling", "meta"]
LABEL = {"meta_opt": "Opt", "meta_sampling": "Sampling", "meta": "Meta", "fnpp_trng": "FNPP",
         "meta_conflicts": "MetaC"}
THESIS_ROW = {"meta_handover": "handover", "meta_small": "small", "meta_cluttered": "cluttered",
              "meta_stack": "stack", "meta_occupied": "occupied", "meta_transfer": "transfer",
              "meta_transfer_obs": "transfer-obs"}

#: The thesis' Table "meta solver results" (seed/table_meta_solver_results.tex, ch. 7): compute
#: time in numeric expansions, Q1 / median / Q3 over 20 runs, normalised by the best median of
#: the problem; {problem: {policy: (Q1, Q2, Q3)}}.
THESIS = {
    "handover": {"meta_opt": (0.9, 1.2, 1.4), "meta_sampling": (1.0, 2.7, 7.0),
                 "meta": (0.9, 1.0, 1.1)},
    "small": {"meta_opt": (0.7, 1.0, 2.3), "meta_sampling": (2.9, 5.8, 11.3),
              "meta": (1.6, 2.4, 3.3)},
    "cluttered": {"meta_opt": (2.1, 3.4, 8.8), "meta_sampling": (0.6, 1.0, 1.5),
                  "meta": (0.7, 2.1, 2.9)},
    "stack": {"meta_opt": (1.3, 1.9, 2.6), "meta_sampling": (0.9, 1.0, 1.1),
              "meta": (0.9, 1.0, 1.2)},
    "occupied": {"meta_opt": (0.7, 1.0, 1.5), "meta_sampling": (1.6, 4.6, 5.9),
                 "meta": (1.7, 1.9, 2.2)},
    "transfer": {"meta_opt": (1.2, 1.8, 2.1), "meta_sampling": (1.5, 2.8, 4.4),
                 "meta": (0.8, 1.0, 1.3)},
    "transfer-obs": {"meta_opt": (5.1, 5.7, 9.1), "meta_sampling": (0.9, 1.0, 1.1),
                     "meta": (2.0, 2.6, 2.9)},
}
#: the thesis' summary row (mean over the problems)
THESIS_SUMMARY = {"meta_opt": (1.7, 2.3, 4.0), "meta_sampling": (1.3, 2.7, 4.6),
                  "meta": (1.2, 1.7, 2.1)}

METRICS = {"time": ("nlp_time", "compute time in numeric expansions (NLP seconds)"),
           "count": ("nlp_count", "numeric expansions (NLPs)"),
           "wall": ("time_s", "wall time of the run (s)")}


def quantile(values: list[float], q: float) -> float:
    """The q-quantile (linear between order statistics, numpy's default); inf when it touches
    an unsolved run."""
    xs = sorted(values)
    if not xs:
        return math.inf
    pos = q * (len(xs) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    if math.isinf(xs[hi]) or math.isinf(xs[lo]):
        return math.inf
    return xs[lo] + (xs[hi] - xs[lo]) * (pos - lo)


def runs_by_cell(records) -> dict:
    """{(problem, solver): [result, ...]}: a job that did not finish is an unsolved run."""
    cells: dict = {}
    for r in records:
        kw = r["kwargs"]
        res = (r.get("result") or {}) if r.get("status") == "ok" else {"solved": False}
        cells.setdefault((kw["problem"], kw["solver"]), []).append(res)
    return cells


def quartiles(runs, field: str) -> tuple[float, float, float]:
    vals = [float(x[field]) if x.get("solved") else math.inf for x in runs]
    return quantile(vals, 0.25), quantile(vals, 0.5), quantile(vals, 0.75)


def normalized(cells, problems, solvers, field: str) -> dict:
    """{problem: {solver: (Q1, Q2, Q3) / best median of the policies}}"""
    out = {}
    for p in problems:
        raw = {s: quartiles(cells.get((p, s), []), field) for s in solvers}
        ref = min((raw[s][1] for s in solvers if s in POLICIES), default=math.inf)
        if not math.isfinite(ref) or ref <= 0:
            ref = min((v[1] for v in raw.values() if math.isfinite(v[1]) and v[1] > 0),
                      default=math.nan)
        out[p] = {s: tuple(x / ref for x in raw[s]) for s in solvers}
    return out


def _fmt(x: float) -> str:
    if math.isnan(x):
        return "–"
    return "inf" if math.isinf(x) else f"{x:.1f}"


def _marked(vals: dict, solvers) -> dict:
    """Each cell's text with the thesis' marks: best of the policies bold, > 1.5 × best with !"""
    out = {s: [_fmt(v) for v in vals[s]] for s in solvers}
    for i in range(3):
        pol = [vals[s][i] for s in solvers if s in POLICIES]
        best = min(pol) if pol else math.nan
        for s in solvers:
            v = vals[s][i]
            if s in POLICIES and v == best and math.isfinite(v):
                out[s][i] = f"**{out[s][i]}**"
            elif math.isfinite(best) and v > 1.5 * best:
                out[s][i] += "!"
    return out


def table(cells, problems, solvers, field: str, title: str, thesis: bool = True) -> str:
    norm = normalized(cells, problems, solvers, field)
    head = ["#", "problem"] + [f"{LABEL.get(s, s)} Q1 / Q2 / Q3" for s in solvers] + ["solved"]
    if thesis:
        head += [f"thesis {LABEL[s]}" for s in POLICIES]
    lines = [f"**{title}** (normalised by the best median of Opt / Sampling / Meta per "
             "problem)", "", "| " + " | ".join(head) + " |",
             "|" + "---|" * len(head)]
    for i, p in enumerate(problems, 1):
        m = _marked(norm[p], solvers)
        row = [str(i), THESIS_ROW.get(p, p)] + [" / ".join(m[s]) for s in solvers]
        row.append(" ".join(f"{sum(1 for x in cells.get((p, s), []) if x.get('solved'))}/"
                            f"{len(cells.get((p, s), []))}" for s in solvers))
        if thesis:
            th = THESIS.get(THESIS_ROW.get(p, ""), {})
            row += [" / ".join(_fmt(x) for x in th[s]) if s in th else "–" for s in POLICIES]
        lines.append("| " + " | ".join(row) + " |")
    summ = {s: tuple(sum(norm[p][s][i] for p in problems) / len(problems) for i in range(3))
            for s in solvers}
    row = ["", "summary (mean)"] + [" / ".join(_fmt(x) for x in summ[s]) for s in solvers] + [""]
    if thesis:
        row += [" / ".join(_fmt(x) for x in THESIS_SUMMARY[s]) for s in POLICIES]
    lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def raw_medians(cells, problems, solvers) -> str:
    """Median seconds and counts, unnormalised (solved runs only)."""
    import statistics

    head = ["problem"] + [f"{LABEL.get(s, s)} NLP s / NLPs / wall s" for s in solvers]
    lines = ["**medians over the solved runs** (not normalised)", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for p in problems:
        row = [THESIS_ROW.get(p, p)]
        for s in solvers:
            ok = [x for x in cells.get((p, s), []) if x.get("solved")]
            if not ok:
                row.append("–")
                continue
            med = [statistics.median(float(x[f]) for x in ok)
                   for f in ("nlp_time", "nlp_count", "time_s")]
            row.append(f"{med[0]:.2f} / {med[1]:.0f} / {med[2]:.2f}")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def goal_check(cells, problems) -> str:
    """The issue's goal, on the thesis' metric: Meta's median ≤ 1.2 and Q3 ≤ 3 everywhere."""
    norm = normalized(cells, problems, SOLVERS, "nlp_time")
    bad = [f"{THESIS_ROW.get(p, p)} ({_fmt(norm[p]['meta'][1])} / {_fmt(norm[p]['meta'][2])})"
           for p in problems if not (norm[p]["meta"][1] <= 1.2 and norm[p]["meta"][2] <= 3.0)]
    if not bad:
        return "Meta: normalised median <= 1.2 and Q3 <= 3 on every problem."
    return "Meta misses median <= 1.2 / Q3 <= 3 on: " + ", ".join(bad)


def format_meta_table(records, problems, solvers, time_limit: float,
                      trajectory: bool = False) -> str:
    """The three normalised tables, the raw medians and (with the three policies) the goal
    check, from benchmark records of ``problems`` × ``solvers``."""
    cells = runs_by_cell(records)
    n_runs = max((len(v) for v in cells.values()), default=0)
    what = "with trajectories" if trajectory else "keyframes only"
    out = [f"{n_runs} seeds per cell, time limit {time_limit:g} s, {what}; an unsolved run "
           "counts as inf.",
           "",
           table(cells, problems, solvers, "nlp_time",
                 "Compute time in numeric expansions (the thesis' metric)"), "",
           table(cells, problems, solvers, "nlp_count", "Numeric expansions (NLP count)",
                 thesis=False), "",
           table(cells, problems, solvers, "time_s", "Wall time", thesis=False), "",
           raw_medians(cells, problems, solvers), "",
           goal_check(cells, problems) if set(POLICIES) <= set(solvers) else ""]
    return "\n".join(out).rstrip() + "\n"
