"""Plots of benchmark summaries beside the thesis' numbers (matplotlib, Agg, PNG).

:func:`plot_benchmark` takes the output of :func:`ftamp.benchmarks.harness.summarize`
(``{(problem, solver): {runs, solved, rate, time_mean, time_std, nlp_mean, nlp_std, ...}}``) and
writes three figures into a folder:

* ``time.png`` — grouped bars (problems on x, one colour per solver) of the mean CPU time of the
  solved runs with their standard deviation as error bars, log y-axis. The thesis' FNPP_trng time
  is a black horizontal tick across each problem's group where known (``REAL_WORLD`` problems get
  the thesis' FNPP time as a black ``x``).
* ``nlps.png`` — the same for the mean NLP count, with the thesis' FNPP_trng NLP counts as ticks.
* ``success.png`` — success rate (validated solved runs / runs) per problem and solver.

A (problem, solver) pair that was run but never solved (rate 0) is drawn as an empty hatched bar
labelled "unsolved"; a pair that was partly solved is labelled ``solved/runs`` above its bar; a
pair that was not run leaves a gap. Problems are ordered by family (``lab``, ``field``, ``work``,
then the others alphabetically) and then numerically (``lab_2`` before ``lab_10``).

The figures are bare :class:`matplotlib.figure.Figure` objects (no pyplot state, no GUI).
"""

from __future__ import annotations

import logging
import math
import re
from pathlib import Path

from ftamp.benchmarks.thesis import FNPP_TRNG, REAL_WORLD
from ftamp.errors import InputError

__all__ = ["plot_benchmark", "sort_problems", "THESIS_GID", "UNSOLVED_GID", "PLOT_NAMES"]

log = logging.getLogger(__name__)

#: ``gid`` of the artists that mark the thesis' numbers (for tests and post-processing)
THESIS_GID = "thesis"
#: ``gid`` of the empty hatched bars of unsolved (problem, solver) pairs
UNSOLVED_GID = "unsolved"
#: the files :func:`plot_benchmark` writes, in order
PLOT_NAMES = ("time.png", "nlps.png", "success.png")

_FAMILY_ORDER = ("lab", "field", "work")
_REQUIRED = ("runs", "solved", "rate", "time_mean", "time_std", "nlp_mean", "nlp_std")
_UNSOLVED_HATCH = "///"


def _label(problem: str) -> str:
    """Axis label of a problem: the name, or a file's stem."""
    p = Path(problem)
    return p.stem if p.suffix in (".yaml", ".yml", ".json") else problem


def _sort_key(problem: str):
    name = _label(problem)
    m = re.fullmatch(r"(.*?)[_-]?(\d+)", name)
    family, num = (m.group(1), int(m.group(2))) if m else (name, -1)
    rank = _FAMILY_ORDER.index(family) if family in _FAMILY_ORDER else len(_FAMILY_ORDER)
    return (rank, family, num, name, problem)


def sort_problems(problems) -> list[str]:
    """Problems ordered by family (lab, field, work, then others alphabetically), then number."""
    return sorted(set(problems), key=_sort_key)


def _check_summary(summary: dict) -> None:
    if not isinstance(summary, dict) or not summary:
        raise InputError("expected a non-empty summary {(problem, solver): stats}", field="summary",
                         value=type(summary).__name__ if not isinstance(summary, dict) else summary)
    for key, d in summary.items():
        if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(k, str) for k in key)):
            raise InputError("summary keys must be (problem, solver) string pairs",
                             field="summary", value=key)
        if not isinstance(d, dict):
            raise InputError("summary values must be dicts", field=f"summary[{key!r}]",
                             value=type(d).__name__)
        missing = [k for k in _REQUIRED if k not in d]
        if missing:
            raise InputError(f"missing keys {missing}", field=f"summary[{key!r}]", value=sorted(d))
        rate = d["rate"]
        if not isinstance(rate, (int, float)) or not 0.0 <= rate <= 1.0:
            raise InputError("rate must be a number in [0, 1]", field=f"summary[{key!r}].rate",
                             value=rate)


def _layout(n_solvers: int):
    """Bar width and the offsets of the solvers' bars inside a group of width 0.8."""
    width = 0.8 / max(1, n_solvers)
    offsets = [(i - (n_solvers - 1) / 2) * width for i in range(n_solvers)]
    return width, offsets


def _new_figure(n_problems: int, n_solvers: int):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    w = min(26.0, max(7.0, 0.35 * n_problems * max(2, n_solvers) + 3.0))
    fig = Figure(figsize=(w, 4.5), dpi=100)
    FigureCanvasAgg(fig)  # render with Agg whatever the global backend is
    return fig


def _colors(n: int):
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def _finish_axes(ax, problems, solvers, title: str, ylabel: str) -> None:
    ax.set_xticks(range(len(problems)))
    labels = [_label(p) for p in problems]
    rot = 45 if len(problems) > 6 else 0
    ax.set_xticklabels(labels, rotation=rot, ha="right" if rot else "center")
    ax.set_xlim(-0.6, len(problems) - 0.4)
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3, which="both")
    ax.set_axisbelow(True)
    # one legend entry per label, solvers first; unsolved bars share one neutral entry
    from matplotlib.patches import Patch

    handles, labs = ax.get_legend_handles_labels()
    seen: dict[str, object] = {}
    for h, lab in zip(handles, labs):
        seen.setdefault(lab, h)
    order = [lab for lab in solvers if lab in seen]
    if "unsolved" in seen:
        seen["unsolved"] = Patch(facecolor="none", edgecolor="0.4", hatch=_UNSOLVED_HATCH)
        order.append("unsolved")
    order += [lab for lab in seen if lab not in order]
    if order:
        ax.legend([seen[lab] for lab in order], order, fontsize="small", loc="upper left",
                  bbox_to_anchor=(1.005, 1.0), borderaxespad=0.0)


def _metric_figure(summary, problems, solvers, mean_key, std_key, thesis: dict, extra: dict,
                   title: str, ylabel: str, thesis_label: str, extra_label: str):
    """Grouped bars of a metric (log y) with the thesis' values as black markers."""
    fig = _new_figure(len(problems), len(solvers))
    ax = fig.add_subplot(1, 1, 1)
    width, offsets = _layout(len(solvers))
    colors = _colors(len(solvers))

    values = [summary[(p, s)][mean_key] for p in problems for s in solvers
              if (p, s) in summary and summary[(p, s)][mean_key] is not None]
    values += [thesis[p] for p in problems if p in thesis]
    values += [extra[p] for p in problems if p in extra]
    positive = [v for v in values if v > 0]
    lo = min(positive) if positive else 1.0
    hi = max(positive) if positive else 10.0
    floor = 10 ** math.floor(math.log10(lo) - 0.5)  # bottom of the axis
    top = 10 ** (math.log10(hi) + 0.4)
    unsolved_h = 10 ** (math.log10(hi) + 0.2)  # empty bars reach above the data

    for j, s in enumerate(solvers):
        for i, p in enumerate(problems):
            d = summary.get((p, s))
            if d is None:
                continue
            x = i + offsets[j]
            mean = d[mean_key]
            if d["solved"] == 0 or mean is None:
                ax.bar(x, unsolved_h - floor, width, bottom=floor, facecolor="none",
                       edgecolor=colors[j], hatch=_UNSOLVED_HATCH, linewidth=1.0,
                       label="unsolved", gid=UNSOLVED_GID)
                ax.text(x, math.sqrt(floor * unsolved_h), "unsolved", rotation=90, ha="center",
                        va="center", fontsize="x-small", color=colors[j])
                continue
            h = max(mean, floor * 1.01)
            std = d[std_key] or 0.0
            err_lo = min(std, h - floor * 1.001)
            ax.bar(x, h - floor, width, bottom=floor, color=colors[j], label=s)
            if std > 0:
                ax.errorbar(x, h, yerr=[[max(0.0, err_lo)], [std]], fmt="none",
                            ecolor="0.2", elinewidth=1.0, capsize=2)
            if d["solved"] < d["runs"]:
                ax.text(x, (h + std) * 1.15, f"{d['solved']}/{d['runs']}", ha="center",
                        va="bottom", fontsize="x-small")

    xs = [i for i, p in enumerate(problems) if p in thesis]
    if xs:
        ax.hlines([thesis[problems[i]] for i in xs], [i - 0.42 for i in xs],
                  [i + 0.42 for i in xs], colors="k", linewidth=2.2, zorder=5,
                  label=thesis_label, gid=THESIS_GID)
    xe = [i for i, p in enumerate(problems) if p in extra]
    if xe:
        ax.plot(xe, [extra[problems[i]] for i in xe], linestyle="none", marker="x", color="k",
                markersize=8, markeredgewidth=2, zorder=5, label=extra_label, gid=THESIS_GID)

    ax.set_yscale("log")
    ax.set_ylim(floor, top)
    _finish_axes(ax, problems, solvers, title, ylabel)
    fig.tight_layout()
    return fig


def _success_figure(summary, problems, solvers):
    fig = _new_figure(len(problems), len(solvers))
    ax = fig.add_subplot(1, 1, 1)
    width, offsets = _layout(len(solvers))
    colors = _colors(len(solvers))
    for j, s in enumerate(solvers):
        for i, p in enumerate(problems):
            d = summary.get((p, s))
            if d is None:
                continue
            x = i + offsets[j]
            if d["rate"] == 0:
                ax.bar(x, 0.02, width, facecolor="none", edgecolor=colors[j],
                       hatch=_UNSOLVED_HATCH, label="unsolved", gid=UNSOLVED_GID)
            else:
                ax.bar(x, d["rate"], width, color=colors[j], label=s)
            ax.text(x, d["rate"] + 0.02, f"{d['solved']}/{d['runs']}", ha="center", va="bottom",
                    fontsize="x-small", rotation=90 if len(solvers) > 2 else 0)
    ax.set_ylim(0.0, 1.25)
    ax.set_yticks([0, 0.25, 0.5, 0.75, 1.0])
    _finish_axes(ax, problems, solvers, "success rate (validated)", "solved / runs")
    fig.tight_layout()
    return fig


def plot_benchmark(summary: dict, out_dir: Path, solvers: list[str] | None = None, *,
                   dpi: int = 120, return_figures: bool = False):
    """Write ``time.png``, ``nlps.png`` and ``success.png`` of a benchmark summary into ``out_dir``.

    ``summary`` is :func:`ftamp.benchmarks.harness.summarize`'s output; ``solvers`` picks and
    orders the solvers (default: those of the summary in order of first appearance). Returns the
    written paths (in :data:`PLOT_NAMES` order); with ``return_figures=True`` returns
    ``(paths, {"time": Figure, "nlps": Figure, "success": Figure})``. The artists marking the
    thesis' numbers carry ``gid == THESIS_GID``, the unsolved bars ``gid == UNSOLVED_GID``.

    Raises :class:`~ftamp.errors.InputError` for an empty or malformed summary or a solver list
    that names no solver of the summary.
    """
    _check_summary(summary)
    in_summary = list(dict.fromkeys(s for _, s in summary))
    if solvers is None:
        solvers = in_summary
    else:
        solvers = list(dict.fromkeys(solvers))
        if not solvers or not set(solvers) & set(in_summary):
            raise InputError(f"no solver of the summary (it has: {', '.join(in_summary)})",
                             field="solvers", value=solvers)
    problems = [p for p in sort_problems(p for p, _ in summary)
                if any((p, s) in summary for s in solvers)]

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figs = {
        "time": _metric_figure(
            summary, problems, solvers, "time_mean", "time_std",
            {p: FNPP_TRNG[p][0] for p in problems if p in FNPP_TRNG},
            {p: REAL_WORLD[p] for p in problems if p in REAL_WORLD},
            "mean CPU time of solved runs (± std)", "time [s]",
            "thesis FNPP_trng", "thesis FNPP"),
        "nlps": _metric_figure(
            summary, problems, solvers, "nlp_mean", "nlp_std",
            {p: FNPP_TRNG[p][1] for p in problems if p in FNPP_TRNG}, {},
            "mean NLP count of solved runs (± std)", "NLPs solved", "thesis FNPP_trng", ""),
        "success": _success_figure(summary, problems, solvers),
    }
    paths = []
    for name, fig in zip(PLOT_NAMES, figs.values()):
        path = out_dir / name
        fig.savefig(path, format="png", dpi=dpi)
        paths.append(path)
        log.info("wrote %s", path)
    return (paths, figs) if return_figures else paths
