"""Drawings of a TAMP Computation Tree (thesis ch. 7) as the meta-solver recorded it.

The meta-solvers (``meta``, ``meta_opt``, ``meta_sampling``; :mod:`ftamp.solvers.meta`) record
the nodes they create in ``Solution.stats["tree"]``. This module lays that tree out top-down
(a tidy tree: each leaf gets a slot as wide as its label, each parent is centred over its
children, one row per generation) and draws it in the thesis' legend:

* **squares** are computational states without free continuous states: **gray** = fixed states
  (the top one is the initial state), **green** = fixed states at the discrete goal (a
  solution), **red** = a numeric expansion that FAILED (a dead child);
* **circles** are computational states with free continuous states: **light blue** = free
  states, **blue** = free states at the discrete goal (a goal candidate);
* **arrows**: black and solid = discrete expansion, gray and dashed = numeric expansion;
* each node is labelled with what created it (the action of a discrete expansion, the steps
  ``x̃ i..K`` a numeric expansion assigned) and with its id and computational level ``l``; the
  path to the solution is drawn thick, nodes whose discrete state has no task plan (pruned by
  c_TASK) faded.

:func:`tree_svg` writes the SVG text itself (no dependency); :func:`draw_tree` writes
``tree.svg`` and, when matplotlib is installed, the same picture as ``tree.png``.
"""

from __future__ import annotations

import os
import textwrap
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import escape

from ftamp.errors import InputError

__all__ = ["TreeDrawing", "tree_of", "layout_tree", "tree_svg", "draw_tree", "STYLE",
           "FIXED_COLOR", "GOAL_COLOR", "FAILED_COLOR", "FREE_COLOR", "FREE_GOAL_COLOR",
           "DISCRETE_COLOR", "NUMERIC_COLOR"]

TREE_FORMAT = "ftamp-meta-tree/1"

FIXED_COLOR = "#9e9e9e"       #: gray square: no free states
GOAL_COLOR = "#2ca02c"        #: green square: fixed states at the discrete goal
FAILED_COLOR = "#d62728"      #: red square: a failed numeric expansion
FREE_COLOR = "#aec7e8"        #: light-blue circle: free states
FREE_GOAL_COLOR = "#1f77b4"   #: blue circle: free states at the discrete goal
DISCRETE_COLOR = "#222222"    #: solid arrow: discrete expansion
NUMERIC_COLOR = "#8c8c8c"     #: dashed arrow: numeric expansion

#: (shape, fill, legend text) per node style
STYLE = {
    "fixed": ("square", FIXED_COLOR, "fixed states (no free states)"),
    "goal": ("square", GOAL_COLOR, "goal: fixed states at the discrete goal"),
    "failed": ("square", FAILED_COLOR, "numeric expansion FAILED"),
    "free": ("circle", FREE_COLOR, "free states"),
    "free_goal": ("circle", FREE_GOAL_COLOR, "free states at the discrete goal"),
}

_R = 8.0            # half the size of a node's shape (px)
_FONT = 9.0         # label font size (px)
_CHAR = 0.56        # average character width, in font sizes (a conservative estimate)
_LINE = 11.0        # label line height (px)
_GAP = 12.0         # horizontal gap between slots (px)
_WRAP = 16          # label line length (characters)
_MARGIN = 16.0
_NODE_KEYS = ("id", "parent", "edge", "kind")


@dataclass(frozen=True)
class TreeDrawing:
    """What :func:`draw_tree` wrote: ``svg`` (and ``png``, or None without matplotlib), with
    the tree's size: ``nodes``, ``discrete`` and ``numeric`` edges, ``failed`` expansions."""

    svg: Path
    png: Path | None
    nodes: int
    discrete: int
    numeric: int
    failed: int


def tree_of(source) -> dict:
    """The recorded tree of ``source`` (a :class:`~ftamp.solution.Solution`, its ``stats``, or
    the tree dict itself), checked: every node has an id equal to its index, a known edge and
    kind, and a parent created before it; exactly one root. Raises
    :class:`~ftamp.errors.InputError` otherwise (e.g. a solution of a solver that records no
    tree)."""
    tree = source
    stats = getattr(source, "stats", None)
    if stats is not None:
        tree = stats.get("tree")
        if tree is None:
            raise InputError("this solution has no computation tree (only the meta-solvers "
                             "meta, meta_opt, meta_sampling, meta_conflicts record one)", field="stats.tree",
                             value=getattr(source, "solver", None))
    elif isinstance(source, dict) and "tree" in source and "nodes" not in source:
        tree = source["tree"]
    if not isinstance(tree, dict) or tree.get("format") != TREE_FORMAT:
        raise InputError(f"not an {TREE_FORMAT} tree", field="tree",
                         value=tree.get("format") if isinstance(tree, dict) else type(tree).__name__)
    nodes = tree.get("nodes")
    if not isinstance(nodes, list) or not nodes:
        raise InputError("a tree needs at least its root node", field="tree.nodes")
    for i, n in enumerate(nodes):
        if not isinstance(n, dict) or any(k not in n for k in _NODE_KEYS):
            raise InputError(f"node {i} lacks one of {', '.join(_NODE_KEYS)}", field="tree.nodes")
        if n["id"] != i:
            raise InputError(f"node {i} has id {n['id']!r}", field="tree.nodes")
        if n["kind"] not in ("fixed", "goal", "failed", "free"):
            raise InputError(f"node {i}: unknown kind", field="tree.nodes", value=n["kind"])
        if i == 0:
            if n["parent"] is not None or n["edge"] != "root":
                raise InputError("node 0 must be the root (no parent)", field="tree.nodes")
        elif not (isinstance(n["parent"], int) and 0 <= n["parent"] < i) \
                or n["edge"] not in ("discrete", "numeric"):
            raise InputError(f"node {i}: its parent must be an earlier node, its edge discrete "
                             f"or numeric", field="tree.nodes", value=n["parent"])
    return tree


def _style(n: dict) -> str:
    if n["kind"] == "free":
        return "free_goal" if n.get("goal") else "free"
    return n["kind"]


def _label(n: dict) -> list[str]:
    """The lines under a node: what created it, then its id and level."""
    if n["edge"] == "root":
        head = ["initial state"]
    elif n["edge"] == "discrete":
        head = textwrap.wrap(str(n.get("action") or "?"), _WRAP, break_long_words=True)[:3]
    else:
        a, b = (n.get("steps") or [None, None])[:2]
        head = [f"x̃{a}" if a == b else f"x̃{a}..x̃{b}"]
        if n["kind"] == "failed":
            head.append("cut short" if n.get("interrupted") else "FAIL")
    return head + [f"N{n['id']} · l={n.get('level', 0)}"]


def _text_width(line: str) -> float:
    return len(line) * _FONT * _CHAR


def layout_tree(tree: dict) -> tuple[dict[int, tuple[float, float]], float, float]:
    """Positions ``{id: (x, y)}`` of the node centres (px, y downwards from the tree's top) and
    the tree's width and height. Children are ordered by creation; a leaf's slot is as wide as
    its label, a parent sits over the middle of its children."""
    nodes = tree_of(tree)["nodes"]
    children: dict[int, list[int]] = {n["id"]: [] for n in nodes}
    for n in nodes[1:]:
        children[n["parent"]].append(n["id"])
    own = {n["id"]: max(2 * _R, max(_text_width(t) for t in _label(n))) + _GAP for n in nodes}
    lines = max(len(_label(n)) for n in nodes)
    row = 2 * _R + lines * _LINE + 34.0
    width: dict[int, float] = {}
    depth: dict[int, int] = {0: 0}
    order = [0]                               # parents before children
    for i in order:
        for c in children[i]:
            depth[c] = depth[i] + 1
            order.append(c)
    for i in reversed(order):
        width[i] = max(own[i], sum(width[c] for c in children[i]))
    pos: dict[int, tuple[float, float]] = {}
    left = {0: 0.0}
    for i in order:                           # each child's slot starts where its left sibling's ends
        x0 = left[i]
        kids = children[i]
        span = sum(width[c] for c in kids)
        x = x0 + (width[i] - span) / 2.0
        for c in kids:
            left[c] = x
            x += width[c]
        if kids:
            first, last = kids[0], kids[-1]
            cx = (left[first] + width[first] / 2.0 + left[last] + width[last] / 2.0) / 2.0
        else:
            cx = x0 + width[i] / 2.0
        pos[i] = (cx, depth[i] * row + _R)
    # a parent is placed before its children's centres are known: recentre bottom-up
    for i in reversed(order):
        kids = children[i]
        if kids:
            pos[i] = ((pos[kids[0]][0] + pos[kids[-1]][0]) / 2.0, pos[i][1])
    height = (max(depth.values()) + 1) * row
    return pos, width[0], height


def _solution_path(nodes: list[dict]) -> set[int]:
    on = set()
    for n in nodes:
        if n.get("solution"):
            i = n["id"]
            while i is not None:
                on.add(i)
                i = nodes[i]["parent"]
    return on


class _Scene:
    """Drawing primitives in px (y downwards), written as SVG or drawn with matplotlib."""

    def __init__(self):
        self.items: list[tuple] = []

    def line(self, x1, y1, x2, y2, color, width=1.0, dashed=False, arrow=False, opacity=1.0):
        self.items.append(("line", x1, y1, x2, y2, color, width, dashed, arrow, opacity))

    def shape(self, kind, x, y, r, fill, stroke="#333333", width=1.0, opacity=1.0,
              dashed=False):
        self.items.append((kind, x, y, r, fill, stroke, width, opacity, dashed))

    def text(self, x, y, s, size=_FONT, anchor="middle", color="#222222", bold=False,
             opacity=1.0):
        self.items.append(("text", x, y, s, size, anchor, color, bold, opacity))


def _arrow_head(x1, y1, x2, y2, size=6.0):
    import math

    a = math.atan2(y2 - y1, x2 - x1)
    pts = [(x2, y2)]
    for s in (+1, -1):
        pts.append((x2 - size * math.cos(a + s * 0.42), y2 - size * math.sin(a + s * 0.42)))
    return pts


def _svg(scene: _Scene, w: float, h: float, title: str) -> str:
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0f}" height="{h:.0f}" '
           f'viewBox="0 0 {w:.0f} {h:.0f}" font-family="DejaVu Sans, Helvetica, Arial, '
           f'sans-serif" font-size="{_FONT:g}" text-anchor="middle" fill="#222222">',
           f"<title>{escape(title)}</title>",
           f'<rect width="{w:.0f}" height="{h:.0f}" fill="#ffffff"/>']
    for it in scene.items:
        kind = it[0]
        if kind == "line":
            _, x1, y1, x2, y2, color, width, dashed, arrow, op = it
            dash = ' stroke-dasharray="4 3"' if dashed else ""
            o = f' opacity="{op:g}"' if op < 1 else ""
            out.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" '
                       f'stroke="{color}" stroke-width="{width:g}"{dash}{o}/>')
            if arrow:
                pts = " ".join(f"{px:.1f},{py:.1f}" for px, py in _arrow_head(x1, y1, x2, y2))
                out.append(f'<polygon points="{pts}" fill="{color}"{o}/>')
        elif kind in ("square", "circle"):
            _, x, y, r, fill, stroke, width, op, dashed = it
            extra = (f' opacity="{op:g}"' if op < 1 else "") + (
                ' stroke-dasharray="3 2"' if dashed else "")
            if kind == "square":
                out.append(f'<rect x="{x - r:.1f}" y="{y - r:.1f}" width="{2 * r:.1f}" '
                           f'height="{2 * r:.1f}" fill="{fill}" stroke="{stroke}" '
                           f'stroke-width="{width:g}"{extra}/>')
            else:
                out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{r:.1f}" fill="{fill}" '
                           f'stroke="{stroke}" stroke-width="{width:g}"{extra}/>')
        else:
            _, x, y, s, size, anchor, color, bold, op = it
            # the root sets font-size, text-anchor and fill of a node label: only others are written
            extra = (f' font-size="{size:g}"' if size != _FONT else "") + (
                f' text-anchor="{anchor}"' if anchor != "middle" else "") + (
                f' fill="{color}"' if color != "#222222" else "") + (
                ' font-weight="bold"' if bold else "") + (
                f' opacity="{op:g}"' if op < 1 else "")
            out.append(f'<text x="{x:.1f}" y="{y:.1f}"{extra}>{escape(s)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _png(scene: _Scene, w: float, h: float, path: Path, max_px: int = 12000) -> Path:
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon, Rectangle

    scale = min(2.0, max_px / max(w, h))
    dpi = 100.0 * scale
    fig = Figure(figsize=(w / 100.0, h / 100.0), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.axis("off")
    pt = 72.0 / 100.0            # one px of the SVG in points
    for z, it in enumerate(scene.items):
        kind = it[0]
        if kind == "line":
            _, x1, y1, x2, y2, color, width, dashed, arrow, op = it
            ax.plot([x1, x2], [y1, y2], color=color, lw=width * pt, alpha=op, zorder=z,
                    linestyle=(0, (4, 3)) if dashed else "-", solid_capstyle="butt")
            if arrow:
                ax.add_patch(Polygon(_arrow_head(x1, y1, x2, y2), closed=True, facecolor=color,
                                     edgecolor="none", alpha=op, zorder=z))
        elif kind in ("square", "circle"):
            _, x, y, r, fill, stroke, width, op, dashed = it
            kw = dict(facecolor=fill, edgecolor=stroke, lw=width * pt, alpha=op, zorder=z,
                      linestyle=(0, (3, 2)) if dashed else "-")
            ax.add_patch(Rectangle((x - r, y - r), 2 * r, 2 * r, **kw) if kind == "square"
                         else Circle((x, y), r, **kw))
        else:
            _, x, y, s, size, anchor, color, bold, op = it
            ax.text(x, y, s, fontsize=size * pt, color=color, alpha=op, zorder=z,
                    ha={"middle": "center", "start": "left", "end": "right"}[anchor],
                    va="baseline", fontweight="bold" if bold else "normal")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", dpi=dpi)
    return path


def _scene(tree: dict, title: str) -> tuple[_Scene, float, float]:
    nodes = tree["nodes"]
    pos, tw, th = layout_tree(tree)
    path = _solution_path(nodes)
    pruned = any(n.get("pruned") for n in nodes)

    sc = _Scene()
    # the legend: the thesis' node and edge styles (all of them, whether the tree uses them or
    # not), then the solution path and pruned nodes where there are some
    legend: list[tuple] = [(k, STYLE[k][2]) for k in STYLE]
    legend += [(e, f"{e} expansion") for e in ("discrete", "numeric")]
    if path:
        legend.append(("path", "path to the solution"))
    if pruned:
        legend.append(("pruned", "pruned: no task plan from its discrete state"))
    item_w = [2 * _R + 26 + _text_width(t) for _, t in legend]
    width = max(tw + 2 * _MARGIN, 640.0, _text_width(title) * 1.25 + 2 * _MARGIN)
    rows, cur, x = [[]], 0.0, 0.0
    for item, iw in zip(legend, item_w):
        if cur + iw > width - 2 * _MARGIN and rows[-1]:
            rows.append([])
            cur = 0.0
        rows[-1].append((item, iw))
        cur += iw
    y = _MARGIN + 12.0
    sc.text(_MARGIN, y, title, size=12.0, anchor="start", bold=True)
    y += 12.0
    for r in rows:
        y += 20.0
        x = _MARGIN
        for (key, text), iw in r:
            cx = x + _R
            if key in STYLE:
                shape, fill, _ = STYLE[key]
                sc.shape(shape, cx, y - 4, _R * 0.85, fill)
            elif key in ("discrete", "numeric"):
                sc.line(x - 4, y - 4, x + 2 * _R + 6, y - 4,
                        DISCRETE_COLOR if key == "discrete" else NUMERIC_COLOR,
                        1.3, dashed=key == "numeric", arrow=True)
            elif key == "path":
                sc.shape("square", cx, y - 4, _R * 0.85, "#ffffff", "#000000", 2.6)
            else:
                sc.shape("circle", cx, y - 4, _R * 0.85, FREE_COLOR, opacity=0.35,
                         dashed=True)
            sc.text(x + 2 * _R + 10, y, text, anchor="start")
            x += iw
    top = y + 26.0
    ox = _MARGIN + max(0.0, (width - 2 * _MARGIN - tw) / 2.0)

    def at(i):
        px, py = pos[i]
        return ox + px, top + py

    for n in nodes[1:]:
        (x1, y1), (x2, y2) = at(n["parent"]), at(n["id"])
        on = n["id"] in path
        numeric = n["edge"] == "numeric"
        below = len(_label(nodes[n["parent"]])) * _LINE + 4.0    # under the parent's label
        sc.line(x1, y1 + _R + below, x2, y2 - _R - 2, NUMERIC_COLOR if numeric else DISCRETE_COLOR,
                2.2 if on else 1.0, dashed=numeric, arrow=True,
                opacity=0.35 if n.get("pruned") else 1.0)
    for n in nodes:
        x, y = at(n["id"])
        shape, fill, _ = STYLE[_style(n)]
        on = n["id"] in path
        op = 0.35 if n.get("pruned") else 1.0
        sc.shape(shape, x, y, _R, fill, "#000000" if on else "#333333", 2.6 if on else 1.0,
                 opacity=op, dashed=bool(n.get("pruned") or n.get("interrupted")))
        for k, line in enumerate(_label(n)):
            sc.text(x, y + _R + 11.0 + k * _LINE, line, opacity=op,
                    color="#555555" if k == len(_label(n)) - 1 else "#222222")
    return sc, width, top + th + _MARGIN


def _title(tree: dict, solution=None) -> str:
    nodes = tree["nodes"]
    numeric = sum(1 for n in nodes if n["edge"] == "numeric")
    failed = sum(1 for n in nodes if n["kind"] == "failed")
    if solution is not None:
        head = f"{solution.problem} · {solution.solver} · seed {solution.seed} · " \
               f"{solution.status} · "
    else:
        head = f"policy {tree.get('policy', '?')} · "
    return (f"{head}{len(nodes)} nodes, {numeric} numeric expansions ({failed} failed)")


def tree_svg(source, title: str | None = None) -> str:
    """The SVG text of the tree of ``source`` (a Solution, its stats or the tree dict)."""
    tree = tree_of(source)
    sol = source if hasattr(source, "stats") else None
    t = title if title is not None else _title(tree, sol)
    sc, w, h = _scene(tree, t)
    return _svg(sc, w, h, t)


def _have_matplotlib() -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def draw_tree(source, out: str | os.PathLike, *, title: str | None = None,
              png: bool | None = None, name: str = "tree") -> TreeDrawing:
    """Write the tree of ``source`` into the folder ``out``: ``<name>.svg`` and, when ``png``
    (default: if matplotlib is installed), ``<name>.png``. ``out`` may instead name the
    ``.svg`` file itself (the PNG goes beside it)."""
    tree = tree_of(source)
    out = Path(out)
    svg_path = out if out.suffix.lower() == ".svg" else out / f"{name}.svg"
    if png is None:
        png = _have_matplotlib()
    sol = source if hasattr(source, "stats") else None
    t = title if title is not None else _title(tree, sol)
    sc, w, h = _scene(tree, t)
    svg_path.parent.mkdir(parents=True, exist_ok=True)
    svg_path.write_text(_svg(sc, w, h, t), encoding="utf-8")
    png_path = _png(sc, w, h, svg_path.with_suffix(".png")) if png else None
    nodes = tree["nodes"]
    return TreeDrawing(svg_path, png_path, len(nodes),
                       sum(1 for n in nodes if n["edge"] == "discrete"),
                       sum(1 for n in nodes if n["edge"] == "numeric"),
                       sum(1 for n in nodes if n["kind"] == "failed"))
