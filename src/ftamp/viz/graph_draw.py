"""Drawings of factored NLPs in the style of the thesis figures (matplotlib, PNG/SVG/PDF).

* Variables are circles, placed in **columns by time step** (keyframe ``k`` in column ``k``,
  the waypoints of the phase that ends at keyframe ``k`` spread between columns ``k-1`` and
  ``k``) and in **rows by entity** (robots first, then objects).
* Constraints (factors) are squares between the variables they connect, with an edge to each:
  collision factors **brown**, trajectory boundaries **gray**, all others white with a black
  border. A *conflict* (a set of factors, e.g. an infeasible subgraph) and chosen variables are
  drawn in **red**.
* Unary factors sit in a small fan above their variable; factors on the same variables are
  fanned out side by side.
* Many collision factors: ``hide=("Collision",)`` leaves factor types out (highlighted factors
  are always drawn), and ``group=True`` (default) draws the collision factors that connect the
  same variables as one square labelled with their number.

The figure is built on a bare :class:`matplotlib.figure.Figure` (no pyplot state, no GUI).
"""

from __future__ import annotations

import os
import re
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ftamp.errors import InputError, UnknownNameError

__all__ = ["DrawResult", "draw_factor_graph", "COLLISION_COLOR", "BOUNDARY_COLOR",
           "HIGHLIGHT_COLOR"]

COLLISION_COLOR = "#8b5a2b"   #: brown
BOUNDARY_COLOR = "#9e9e9e"    #: gray
HIGHLIGHT_COLOR = "#d62728"   #: red
_VAR_FACE = "#ffffff"
_TRAJ_FACE = "#eeeeee"


@dataclass(frozen=True)
class DrawResult:
    """What was drawn: ``n_factors`` of the graph, ``n_drawn`` of them drawn (as ``n_squares``
    squares after grouping), ``n_hidden`` left out by ``hide``; ``highlighted_factors`` and
    ``highlighted_variables`` are the numbers drawn in red."""

    path: Path
    n_variables: int
    n_factors: int
    n_drawn: int
    n_squares: int
    n_hidden: int
    highlighted_factors: int
    highlighted_variables: int


def _nlp_of(graph):
    from ftamp.nlp.graph import FactoredNLP

    if isinstance(graph, FactoredNLP):
        return graph
    nlp = getattr(graph, "nlp", None)
    if isinstance(nlp, FactoredNLP):
        return nlp
    raise InputError("expected a PNTCGraph or a FactoredNLP", field="graph",
                     value=type(graph).__name__)


def _resolve_factors(nlp, items) -> set[int]:
    """Factor ids (``id(f)``) from Factor objects, factor names or indices."""
    factors = list(nlp.factors)
    by_name: dict[str, list] = defaultdict(list)
    for f in factors:
        by_name[f.name].append(f)
    ids = {id(f) for f in factors}
    out: set[int] = set()
    for it in items:
        if isinstance(it, bool):
            raise InputError("not a factor", field="highlight_factors", value=it)
        if isinstance(it, int):
            if not 0 <= it < len(factors):
                raise UnknownNameError("factor index out of range", field="highlight_factors",
                                       value=it)
            out.add(id(factors[it]))
        elif isinstance(it, str):
            if it not in by_name:
                raise UnknownNameError("no factor of this name in the graph",
                                       field="highlight_factors", value=it)
            out.update(id(f) for f in by_name[it])
        elif id(it) in ids:
            out.add(id(it))
        else:
            raise UnknownNameError("factor is not in the graph", field="highlight_factors",
                                   value=getattr(it, "name", repr(it)))
    return out


_TAU = re.compile(r"_(\d+)$")


def _layout(nlp):
    """{key: (x, y, is_waypoint)} and the row names."""
    vars_ = list(nlp.variables)
    rows: list[str] = []
    robots = [v.entity for v in vars_ if v.vtype == "robot_conf"]
    objects = [v.entity for v in vars_ if v.vtype == "object_pose"]
    for e in robots + objects + [v.entity or v.key for v in vars_]:
        if e not in rows:
            rows.append(e)
    row_of = {e: i for i, e in enumerate(rows)}
    # waypoints per (entity, phase)
    groups: dict[tuple, list] = defaultdict(list)
    for v in vars_:
        if v.vtype == "trajectory":
            groups[(v.entity, v.time)].append(v)
    wp_index: dict[str, tuple[int, int]] = {}
    for g in groups.values():
        def idx(v):
            m = _TAU.search(v.key)
            return int(m.group(1)) if m else 0
        g.sort(key=idx)
        for i, v in enumerate(g):
            wp_index[v.key] = (i, len(g))
    pos = {}
    for v in vars_:
        y = -float(row_of[v.entity or v.key])
        t = v.time if v.time is not None else -1
        if v.key in wp_index:
            i, n = wp_index[v.key]
            x = (t - 1) + (i + 1) / (n + 1)
            pos[v.key] = (x, y - 0.32, True)
        else:
            pos[v.key] = (float(t), y, False)
    return pos, rows


def _color(ftype: str, name: str) -> tuple[str, str]:
    """(face, edge) of a factor square."""
    if ftype == "Collision" or name.startswith(("Collision", "SelfCollision")):
        return COLLISION_COLOR, "#3b2412"
    if ftype == "Boundary":
        return BOUNDARY_COLOR, "#555555"
    return "#ffffff", "#000000"


def draw_factor_graph(graph, path: str | os.PathLike, highlight_factors: Iterable = (),
                      highlight_variables: Iterable[str] = (), title: str | None = None, *,
                      hide: Iterable[str] = (), group: bool = True, labels: bool = True,
                      dpi: int = 130) -> DrawResult:
    """Draw ``graph`` (a :class:`~ftamp.pntc.builder.PNTCGraph` or a
    :class:`~ftamp.nlp.FactoredNLP`) into ``path`` (``.png``, ``.svg`` or ``.pdf``).

    ``highlight_factors``: Factor objects, factor names or indices into ``nlp.factors`` (a
    conflict), drawn red; ``highlight_variables``: variable keys, drawn red. ``hide``: factor
    types (``ftype``, e.g. ``"Collision"``, ``"Smoothness"``) to leave out. ``group``: one
    square per set of collision factors on the same variables. Returns a :class:`DrawResult`.
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    path = Path(path)
    if path.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InputError("picture must end in .png, .svg or .pdf", field="path", value=str(path))
    nlp = _nlp_of(graph)
    hl_f = _resolve_factors(nlp, highlight_factors)
    hl_v = set()
    for k in highlight_variables:
        if k not in nlp:
            raise UnknownNameError("no variable of this key in the graph",
                                   field="highlight_variables", value=k)
        hl_v.add(k)
    hide = {str(h) for h in hide}
    pos, rows = _layout(nlp)

    # squares: (keys, ftype-class) -> factors
    squares: dict[tuple, list] = {}
    n_hidden = 0
    for i, f in enumerate(nlp.factors):
        red = id(f) in hl_f
        if f.ftype in hide and not red:
            n_hidden += 1
            continue
        collision = _color(f.ftype, f.name)[0] == COLLISION_COLOR
        if group and collision:
            key = ("group", tuple(sorted(f.keys)), red)
        else:
            key = ("one", i)
        squares.setdefault(key, []).append(f)

    # positions of the squares
    placed: dict[tuple, int] = defaultdict(int)
    sq_pos = {}
    for key, fs in squares.items():
        ks = fs[0].keys
        xs = [pos[k][0] for k in ks]
        ys = [pos[k][1] for k in ks]
        if len(ks) == 1:
            x0, y0 = xs[0], ys[0]
            slot = (round(x0, 4), round(y0, 4), 1)
            n = placed[slot]
            placed[slot] += 1
            small = pos[ks[0]][2]
            r = 0.17 if small else 0.36
            # fan above the variable: centre, right, left, further right, ...
            off = (0, 1, -1, 2, -2, 3, -3, 4, -4)[n % 9] * (0.07 if small else 0.16)
            sq_pos[key] = (x0 + off, y0 + r + (0.06 if small else 0.1) * (n // 9))
        else:
            x0, y0 = sum(xs) / len(xs), sum(ys) / len(ys)
            if all(abs(y - ys[0]) < 1e-9 for y in ys) and len(set(xs)) > 1:
                y0 -= 0.16          # between variables of one row: just below the line
            elif max(xs) - min(xs) < 1e-9:
                x0 += 0.3           # one column: beside it, clear of the unary fans
            slot = (round(x0, 4), round(y0, 4), len(ks))
            n = placed[slot]
            placed[slot] += 1
            off = (0, 1, -1, 2, -2, 3, -3)[n % 7] * 0.13
            sq_pos[key] = (x0 + off, y0 + 0.1 * (n // 7))

    xs = [p[0] for p in pos.values()] + [p[0] for p in sq_pos.values()] or [0.0]
    ys = [p[1] for p in pos.values()] + [p[1] for p in sq_pos.values()] or [0.0]
    x_lo, x_hi = min(xs) - 0.6, max(xs) + 0.5
    y_lo, y_hi = min(ys) - 0.5, max(ys) + 0.5
    width = min(40.0, max(5.0, 1.9 * (x_hi - x_lo) + 1.5))
    height = min(30.0, max(3.0, 1.5 * (y_hi - y_lo) + 0.8))
    fig = Figure(figsize=(width, height), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 0.92 if title else 1.0))
    ax.set_xlim(x_lo - 0.6, x_hi)
    ax.set_ylim(y_lo, y_hi)
    ax.set_aspect("equal")
    ax.axis("off")

    # row names and time columns
    for i, e in enumerate(rows):
        ax.text(x_lo - 0.5, -i, e, ha="left", va="center", fontsize=11, style="italic")
    times = sorted({v.time for v in nlp.variables if v.time is not None and
                    not pos[v.key][2]})
    for t in times:
        ax.text(t, y_lo + 0.15, f"k = {t}", ha="center", va="bottom", fontsize=9, color="#555")

    # edges first (under the nodes)
    for key, fs in squares.items():
        red = any(id(f) in hl_f for f in fs)
        sx, sy = sq_pos[key]
        for k in fs[0].keys:
            vx, vy, _ = pos[k]
            ax.plot([sx, vx], [sy, vy], color=HIGHLIGHT_COLOR if red else "#444444",
                    lw=1.4 if red else 0.6, zorder=1)
    n_red_f = 0
    for key, fs in squares.items():
        red = [f for f in fs if id(f) in hl_f]
        n_red_f += len(red)
        face, edge = _color(fs[0].ftype, fs[0].name)
        if red:
            face, edge = HIGHLIGHT_COLOR, "#7a0000"
        sx, sy = sq_pos[key]
        small = all(pos[k][2] for k in fs[0].keys)
        s = 0.07 if small else 0.12
        ax.add_patch(Rectangle((sx - s / 2, sy - s / 2), s, s, facecolor=face, edgecolor=edge,
                               lw=1.0, zorder=3))
        if len(fs) > 1:
            ax.text(sx + s * 0.6, sy + s * 0.6, f"×{len(fs)}", fontsize=7, zorder=4,
                    color=edge if not red else HIGHLIGHT_COLOR)
        elif labels and not small and face != COLLISION_COLOR:
            ax.text(sx, sy - s * 0.75, fs[0].ftype, fontsize=6, ha="center", va="top",
                    color="#333", zorder=4)
    for v in nlp.variables:
        x, y, small = pos[v.key]
        red = v.key in hl_v
        r = 0.05 if small else 0.13
        ax.add_patch(Circle((x, y), r, facecolor=HIGHLIGHT_COLOR if red else
                            (_TRAJ_FACE if small else _VAR_FACE),
                            edgecolor="#7a0000" if red else "#000000", lw=1.0, zorder=5))
        if labels and not small:
            ax.text(x, y, v.key, fontsize=7, ha="center", va="center", zorder=6)
    if title:
        fig.suptitle(title, fontsize=12, y=0.985)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format=path.suffix.lower().lstrip("."))
    n_drawn = sum(len(fs) for fs in squares.values())
    return DrawResult(path, len(nlp.variables), len(nlp.factors), n_drawn, len(squares),
                      n_hidden, n_red_f, len(hl_v))
