"""Sampling-based seeds of the trajectory variables: a collision-free path per phase where the
straight line between the keyframes is not.

:func:`~ftamp.pntc.relax.interpolate_trajectories` starts every phase's waypoints on the
straight line between its two keyframes; a local optimiser started there cannot leave a wall
the line passes through (a maze, a corner to turn a long object round). :func:`seed_paths`
replaces the waypoints of such a phase by a path found by RRT-Connect (Kuffner & LaValle 2000)
in the moving robot's joint space, shortened by random shortcuts and resampled at equal arc
length to the phase's waypoint count. A configuration is free when every inequality factor of
the phase's collision model at one waypoint — the optimiser's own capsules, margin and held
object, with every other variable at its start value — holds (:class:`PhaseChecker`); the
optimiser then only has to polish the path, and the validator checks the result as always.

Only phases where one robot moves are seeded (the others keep their straight lines); a phase
whose straight line is free, or whose path is not found within its budget, keeps the line. A
keyframe of a pick or a place touches what it grasps (the waypoint next to it is exempt from
that pair in the collision model too): the factors a keyframe violates are skipped within 1.5×
its penetration depth plus a step of it (joint-space distance).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ftamp.nlp.assembly import Assembly
from ftamp.nlp.factor import Kind
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.values import Values
from ftamp.nlp.variable import VarType

__all__ = ["PathConfig", "PathReport", "PhaseChecker", "rrt_connect", "seed_paths"]


@dataclass(frozen=True)
class PathConfig:
    """Settings of :func:`seed_paths`."""

    #: the longest RRT step (joint-space distance: radians and metres); edges are checked at
    #: a quarter of it
    step: float = 0.15
    #: seconds per phase
    budget_s: float = 2.0
    #: tree nodes per phase
    max_nodes: int = 4000
    #: random shortcut attempts on a found path
    shortcuts: int = 60


@dataclass
class PathReport:
    """What :func:`seed_paths` did: phases whose line was in collision, and of those the ones
    seeded with a path (the rest kept their straight line)."""

    blocked: list[tuple[str, int]]
    seeded: list[tuple[str, int]]
    checks: int = 0
    time_s: float = 0.0


class PhaseChecker:
    """Whether a configuration of robot ``robot`` is free in phase ``k`` of ``graph``: the
    inequality factors at the phase's waypoint with the most of them, the other variables at
    ``values``. :meth:`contact` gives the factors a configuration violates (at a keyframe:
    what it touches), which :meth:`free` may be told to skip."""

    def __init__(self, graph, values: Values, robot: str, k: int):
        nlp = graph.nlp
        keys = [v.key for v in nlp.variables
                if v.vtype == VarType.TRAJECTORY and v.entity == robot and v.time == k]
        own = set(keys)
        by_key = {key: [f for f in nlp.factors if key in f.keys and f.kind is Kind.INEQ
                        and not (set(f.keys) - {key}) & own] for key in keys}
        self.key = max(keys, key=lambda key: len(by_key[key]))
        factors = by_key[self.key]
        self.n_factors = len(factors)
        self.checks = 0
        if not factors:
            self._asm = None
            return
        used = {k2 for f in factors for k2 in f.keys}
        sub = FactoredNLP([v for v in nlp.variables if v.key in used], factors,
                          name=f"free({robot}@{k})")
        self._asm = Assembly(sub, dense=True)
        self._x = self._asm.to_vector(values)
        o = self._asm.offset[self.key]
        self._slot = slice(o, o + sub.variable(self.key).dim)
        self._row_factor = np.repeat(np.arange(len(factors)), [f.dim for f in factors])

    def _rows(self, q: np.ndarray) -> np.ndarray:
        self.checks += 1
        self._x[self._slot] = q
        r = self._asm.evaluate(self._x, jac=False).r
        return np.where(np.isfinite(r), r, np.inf)

    def contact(self, q: np.ndarray) -> tuple[np.ndarray, float]:
        """(mask of the factors ``q`` violates, the largest violation)."""
        if self._asm is None:
            return np.zeros(0, bool), 0.0
        r = self._rows(q)
        bad = np.zeros(self.n_factors, bool)
        bad[self._row_factor[r > 0.0]] = True
        return bad, float(max(r.max(), 0.0))

    def free(self, q: np.ndarray, skip: np.ndarray | None = None) -> bool:
        """Every factor holds at ``q`` (but those of the mask ``skip``)."""
        if self._asm is None:
            return True
        r = self._rows(q)
        if skip is not None and skip.any():
            r = r[~skip[self._row_factor]]
        return bool(r.size == 0 or r.max() <= 0.0)


def _edge_free(a: np.ndarray, b: np.ndarray, free, step: float) -> bool:
    n = int(np.ceil(np.linalg.norm(b - a) / step))
    return all(free(a + (b - a) * (i / n)) for i in range(1, n + 1)) if n else free(b)


def rrt_connect(a: np.ndarray, b: np.ndarray, free, lower: np.ndarray, upper: np.ndarray,
                rng: np.random.Generator, *, step: float, max_nodes: int,
                deadline: float) -> list[np.ndarray] | None:
    """A path from ``a`` to ``b`` (both included) whose configurations ``free`` accepts at
    resolution ``step / 4``, or None within ``max_nodes`` nodes per tree and the deadline."""
    check = step / 4

    def extend(tree, parent, q):
        """Grow ``tree`` one step towards ``q``: the new node's index, or None."""
        d = np.linalg.norm(np.asarray(tree) - q, axis=1)
        i = int(np.argmin(d))
        near = tree[i]
        new = q if d[i] <= step else near + (q - near) * (step / d[i])
        if not _edge_free(near, new, free, check):
            return None
        tree.append(new)
        parent.append(i)
        return len(tree) - 1

    def connect(tree, parent, q):
        """Grow ``tree`` towards ``q`` until it reaches it or is blocked: reached or not."""
        while True:
            j = extend(tree, parent, q)
            if j is None:
                return False, None
            if np.linalg.norm(tree[j] - q) < 1e-9:
                return True, j

    def trace(tree, parent, i):
        out = []
        while i >= 0:
            out.append(tree[i])
            i = parent[i]
        return out

    ta, pa, tb, pb = [a.copy()], [-1], [b.copy()], [-1]
    swapped = False
    while len(ta) + len(tb) < 2 * max_nodes and time.perf_counter() < deadline:
        q = rng.uniform(lower, upper)
        j = extend(ta, pa, q)
        if j is not None:
            ok, k = connect(tb, pb, ta[j])
            if ok:
                left, right = trace(ta, pa, j)[::-1], trace(tb, pb, k)
                path = left + right[1:]
                return path[::-1] if swapped else path
        ta, pa, tb, pb = tb, pb, ta, pa
        swapped = not swapped
    return None


def _shortcut(path: list[np.ndarray], free, step: float, rng: np.random.Generator,
              tries: int) -> list[np.ndarray]:
    path = list(path)
    for _ in range(tries):
        if len(path) < 3:
            break
        i, j = sorted(rng.choice(len(path), 2, replace=False))
        if j - i < 2:
            continue
        if _edge_free(path[i], path[j], free, step / 4):
            path = path[:i + 1] + path[j:]
    return path


def _resample(path: list[np.ndarray], n: int) -> list[np.ndarray]:
    """``n`` configurations at equal arc length along ``path`` (its ends included)."""
    P = np.asarray(path)
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return [P[0].copy() for _ in range(n)]
    out = []
    for t in np.linspace(0.0, s[-1], n):
        i = min(int(np.searchsorted(s, t, side="right")) - 1, len(seg) - 1)
        a = 0.0 if seg[i] <= 0 else (t - s[i]) / seg[i]
        out.append((1 - a) * P[i] + a * P[i + 1])
    return out


def _phases(graph) -> dict[tuple[str, int], list]:
    """(robot, phase) -> its waypoint variables in order."""
    out: dict[tuple[str, int], list] = {}
    robots = graph.domain.world.robots
    for v in graph.nlp.variables:
        if v.vtype == VarType.TRAJECTORY and v.entity in robots:
            out.setdefault((v.entity, v.time), []).append(v)
    for vs in out.values():
        vs.sort(key=lambda v: v.meta["waypoint"])
    return out


def seed_paths(graph, keyframes: Values, init: Values, rng: np.random.Generator,
               config: PathConfig | None = None, deadline: float | None = None
               ) -> tuple[Values, PathReport]:
    """``init`` (the straight-line trajectories of ``graph``, a trajectory graph built on the
    solved ``keyframes``) with the waypoints of every blocked one-robot phase replaced by a
    free path where one is found (module docstring)."""
    cfg = config or PathConfig()
    t0 = time.perf_counter()
    out = init.copy()
    report = PathReport([], [])
    phases = _phases(graph)
    moving: dict[int, list[str]] = {}
    for (r, k) in phases:
        a, b = np.asarray(keyframes[f"{r}_{k - 1}"]), np.asarray(keyframes[f"{r}_{k}"])
        if np.linalg.norm(b - a) > 1e-9:
            moving.setdefault(k, []).append(r)
    for (r, k), vs in sorted(phases.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        if moving.get(k) != [r]:
            continue
        if deadline is not None and time.perf_counter() > deadline:
            break
        a, b = np.asarray(keyframes[f"{r}_{k - 1}"], float), np.asarray(keyframes[f"{r}_{k}"], float)
        chk = PhaseChecker(graph, init, r, k)
        # what each keyframe touches (the object it grasps or releases) is no obstacle near it:
        # within its penetration depth (and a step) of that keyframe
        ends = []
        for q_end in (a, b):
            mask, depth = chk.contact(q_end)
            ends.append((q_end, mask, 1.5 * depth + cfg.step))

        def free(q, chk=chk, ends=ends):
            skip = None
            for q_end, mask, radius in ends:
                if mask.any() and np.linalg.norm(q - q_end) <= radius:
                    skip = mask if skip is None else (skip | mask)
            return chk.free(q, skip)

        line_free = _edge_free(a, b, free, cfg.step / 4)
        if line_free:
            report.checks += chk.checks
            continue
        report.blocked.append((r, k))
        v0 = vs[0]
        lo = np.where(np.isfinite(v0.lower), v0.lower, np.minimum(a, b) - 1.0)
        hi = np.where(np.isfinite(v0.upper), v0.upper, np.maximum(a, b) + 1.0)
        until = time.perf_counter() + cfg.budget_s
        if deadline is not None:
            until = min(until, deadline)
        path = rrt_connect(a, b, free, lo, hi, rng, step=cfg.step, max_nodes=cfg.max_nodes,
                           deadline=until)
        if path is not None:
            path = _shortcut(path, free, cfg.step, rng, cfg.shortcuts)
            for v, q in zip(vs, _resample(path, len(vs))):
                out[v.key] = q
            report.seeded.append((r, k))
        report.checks += chk.checks
    report.time_s = time.perf_counter() - t0
    return out, report
