"""Generators of the scalability families of the Factored-NLP planner chapter (thesis ch. 5,
"Scalability"; the paper's appendix D), in the Laboratory scene of ``problems/lab_1.yaml``.

* :func:`tower_problem` — "stacking boxes in pairs with two arms", 4 to 32 blocks: the blocks
  stand in two grids, one in each arm's reach; the goal puts every odd block on its partner
  (``b1`` on ``b0``, ``b3`` on ``b2``, ...). N0 = N = ``n_blocks`` (one pick and one place per
  pair; each pair lies within one arm's reach, so no handover is needed): the largest instance,
  32 blocks, needs a 32-action plan as in the thesis.
* :func:`cluttered_table_problem` — "placing 6 blocks at goal poses on a cluttered table" with
  1 to 6 movable obstacles: six 0.04 m goal spots (a spot holds one block, see ``lab_1.yaml``),
  three per arm; obstacle ``k`` stands on spot ``k``. N0 = 12 (the discrete model lets a block
  share a spot), N = 12 + 2 * ``n_obstacles`` (each obstacle is picked and placed elsewhere first,
  grippers free at the end).

* :func:`packed_problem` — tight packing (``packed_3`` .. ``packed_8``): N cubes onto one pad
  whose length leaves their centres only 1 cm of slack in all, so the cubes fit only side by
  side in one row, 1 cm (the collision margin) apart — the classic hard case of sampling-based
  TAMP (PDDLStream's ``packed`` example). One Panda for N ≤ 5, two (the lab's) for N ≥ 6.

All return validated :class:`~ftamp.scene.Problem` objects (built with
:func:`ftamp.scene.problem_from_dict`); :func:`write_family` writes the whole family as YAML files.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from ftamp.errors import InputError
from ftamp.scene import Problem, dump_problem, problem_from_dict

__all__ = ["TOWER_SIZES", "CLUTTER_SIZES", "PACKED_SIZES", "tower_problem", "cluttered_table_problem",
           "packed_problem",
           "scalability_names", "scalability_problem", "write_family"]

#: block counts of the tower family (thesis: 4 -> 32)
TOWER_SIZES: tuple[int, ...] = (4, 8, 12, 16, 20, 24, 28, 32)
#: obstacle counts of the cluttered-table family (thesis: 1 -> 6)
CLUTTER_SIZES: tuple[int, ...] = (1, 2, 3, 4, 5, 6)
#: cube counts of the tight-packing family
PACKED_SIZES: tuple[int, ...] = (3, 4, 5, 6, 7, 8)

_CUBE = 0.05                         # [m] side of the packed cubes
_PACK_MARGIN = 0.01                  # [m] the collision margin of the packing problems
_PACK_SLACK = 0.01                   # [m] free play of the cubes' centres along the pad, in all

_BLOCK = [0.06, 0.15, 0.09]          # the lab block; turned 90 deg: 0.15 m along x, 0.06 m along y
_BASES = {"Q": (-0.4, -0.3), "W": (0.4, -0.3)}
_TABLE_HALF = (1.15, 0.62)
_REACH = (0.3, 0.72)                 # [m] horizontal distance from the base that is comfortably reachable


def _lab_scene(surfaces: list[dict[str, Any]] | None = None) -> dict[str, Any]:
    return {
        "format": "ftamp-problem/1",
        "robots": [
            {"name": "Q", "kind": "panda", "base": {"xyz": [-0.4, -0.3, 0.6], "yaw_deg": 90}},
            {"name": "W", "kind": "panda", "base": {"xyz": [0.4, -0.3, 0.6], "yaw_deg": 90}},
        ],
        "surfaces": [{"name": "table", "size": [2.3, 1.24, 0.1], "pose": {"xyz": [0.0, 0.0, 0.55]},
                      "color": [0.8, 0.8, 0.8]}] + list(surfaces or []),
        "actions": {"pick": {}, "place": {}, "handover": {}},
        # the thesis' placement model, so that the figures stay comparable (new files: stable)
        "settings": {"placement": "centre"},
    }


def _block(name: str, parent: str, x: float, y: float, color) -> dict[str, Any]:
    return {"name": name, "kind": "block", "size": list(_BLOCK), "init_parent": parent,
            "init_pose": {"at": [round(x, 4), round(y, 4)], "yaw_deg": 90}, "color": list(color)}


def _arm_cells(robot: str) -> list[tuple[float, float, float]]:
    """Grid cells (pairs of cells stacked in y: (x, y) and (x, y + dy)) on the arm's side of the
    table, within its comfortable reach; ordered by distance from the base."""
    bx, by = _BASES[robot]
    side = -1.0 if robot == "Q" else 1.0
    dx, dy = 0.2, 0.12                # 0.05 m between blocks along x, 0.06 m along y (fingers)
    cells = []
    for i in range(6):
        x = side * (0.1 + 0.075 + i * dx)          # x = 0.175, 0.375, ... away from the middle
        if abs(x) + 0.075 > _TABLE_HALF[0] - 0.02:
            continue
        for j in range(5):
            y0 = -0.05 + j * 2 * dy
            y1 = y0 + dy
            if y1 + 0.03 > _TABLE_HALF[1] - 0.02:
                continue
            d = max(math.hypot(x - bx, y - by) for y in (y0, y1))
            dmin = min(math.hypot(x - bx, y - by) for y in (y0, y1))
            if dmin >= _REACH[0] and d <= _REACH[1]:
                cells.append((d, x, y0, y1))
    cells.sort()
    return [(x, y0, y1) for _, x, y0, y1 in cells]


def tower_problem(n_blocks: int) -> Problem:
    """Two arms stack ``n_blocks`` blocks in pairs (``n_blocks`` even, 2..32).

    Pairs alternate between the arms (pair 0 for Q, pair 1 for W, ...); a pair's two blocks stand
    0.12 m apart along y in one arm's reach, and the goal is ``b{2i+1}`` on ``b{2i}``.
    """
    if isinstance(n_blocks, bool) or not isinstance(n_blocks, int) or n_blocks < 2 or n_blocks % 2:
        raise InputError("n_blocks must be an even integer >= 2", field="n_blocks", value=n_blocks)
    cells = {r: _arm_cells(r) for r in ("Q", "W")}
    n_pairs = n_blocks // 2
    per_arm = {"Q": (n_pairs + 1) // 2, "W": n_pairs // 2}
    for r, k in per_arm.items():
        if k > len(cells[r]):
            raise InputError(f"at most {2 * min(len(c) for c in cells.values())} blocks fit in the "
                             "arms' reach", field="n_blocks", value=n_blocks)
    objects, goal, used = [], {}, {"Q": 0, "W": 0}
    for i in range(n_pairs):
        r = "Q" if i % 2 == 0 else "W"
        x, y0, y1 = cells[r][used[r]]
        used[r] += 1
        lo, hi = f"b{2 * i}", f"b{2 * i + 1}"
        shade = 0.3 + 0.6 * i / max(n_pairs - 1, 1)
        objects.append(_block(lo, "table", x, y0, [shade, 0.4, 1.0 - shade]))
        objects.append(_block(hi, "table", x, y1, [1.0 - shade, 0.8, shade]))
        goal[hi] = lo
    d = _lab_scene()
    d.update({
        "name": f"tower_{n_blocks}",
        "description": (f"Scalability (thesis ch. 5): two Pandas stack {n_blocks} lab blocks in "
                        f"{n_pairs} pairs, each pair within one arm's reach; N0 = N = {n_blocks}."),
        "objects": objects,
        "goal": {"parents": goal, "robots": {"Q": "free", "W": "free"}},
    })
    return problem_from_dict(d, source=f"<tower_problem({n_blocks})>")


#: goal spots (x, y) of the cluttered table, three per arm (0.47..0.53 m from their arm's base)
_SPOTS = ((-0.55, 0.15), (0.55, 0.15), (-0.35, 0.15), (0.35, 0.15), (-0.15, 0.15), (0.15, 0.15))
#: start of the six goal blocks: g0, g2, g4 on the left (Q), g1, g3, g5 on the right (W)
_STARTS = ((-0.8, 0.1), (0.8, 0.1), (-0.8, 0.3), (0.8, 0.3), (-0.6, 0.42), (0.6, 0.42))


def cluttered_table_problem(n_obstacles: int) -> Problem:
    """Six blocks ``g0..g5`` to six goal spots ``spot0..spot5`` with ``n_obstacles`` (1..6)
    movable obstacles ``o0..`` standing on the first spots.

    Spot ``k`` and block ``gk`` are on the same side (Q: even k, W: odd k), so no handover is
    needed; N0 = 12, N = 12 + 2 * n_obstacles.
    """
    if isinstance(n_obstacles, bool) or not isinstance(n_obstacles, int) or not 0 <= n_obstacles <= 6:
        raise InputError("n_obstacles must be an integer in 0..6", field="n_obstacles",
                         value=n_obstacles)
    spots = [{"name": f"spot{k}", "size": [0.04, 0.04, 0.02],
              "pose": {"xyz": [x, y, 0.61]}, "color": [0.1, 0.9, 0.1]}
             for k, (x, y) in enumerate(_SPOTS)]
    objects = [_block(f"g{k}", "table", x, y, [0.2, 0.4 + 0.1 * k, 1.0])
               for k, (x, y) in enumerate(_STARTS)]
    objects += [_block(f"o{k}", f"spot{k}", 0.0, 0.0, [0.55, 0.35, 0.15])
                for k in range(n_obstacles)]
    d = _lab_scene(spots)
    d.update({
        "name": f"cluttered_{n_obstacles}",
        "description": (f"Scalability (thesis ch. 5): two Pandas put six blocks on six goal spots; "
                        f"{n_obstacles} movable obstacle(s) occupy spots and must be moved away "
                        f"first; N0 = 12, N = {12 + 2 * n_obstacles}."),
        "objects": objects,
        "goal": {"parents": {f"g{k}": f"spot{k}" for k in range(6)},
                 "robots": {"Q": "free", "W": "free"}},
    })
    return problem_from_dict(d, source=f"<cluttered_table_problem({n_obstacles})>")


def packed_problem(n_blocks: int) -> Problem:
    """``n_blocks`` (3..8) cubes ``c0..`` of side 5 cm, standing apart on the table, all to go
    onto the pad ``pack``. The pad is 7 cm deep and ``(N - 1) · 6 cm + 1 cm`` long: a cube is
    on it when its centre is over the pad (the thesis' ``centre`` placement), and cubes keep
    the 1 cm collision margin from each other, so the centres fit only in one row along the
    pad with 1 cm of play in all (the cubes may overhang the pad's ends). One Panda ``Q`` in
    front of the pad for N ≤ 5; for N ≥ 6 the lab's two Pandas ``Q`` and ``W``, the cubes
    split between their sides. The discrete plan is N picks and N places; the hard part is
    geometric: where each cube goes, and grasps whose fingers stay clear of the neighbours."""
    if isinstance(n_blocks, bool) or not isinstance(n_blocks, int) or n_blocks not in PACKED_SIZES:
        raise InputError(f"n_blocks must be one of {list(PACKED_SIZES)}", field="n_blocks",
                         value=n_blocks)
    n = n_blocks
    length = round((n - 1) * (_CUBE + _PACK_MARGIN) + _PACK_SLACK, 4)
    two = n >= 6
    robots = ([{"name": "Q", "kind": "panda", "base": {"xyz": [-0.4, -0.3, 0.6], "yaw_deg": 90}},
               {"name": "W", "kind": "panda", "base": {"xyz": [0.4, -0.3, 0.6], "yaw_deg": 90}}]
              if two else
              [{"name": "Q", "kind": "panda", "base": {"xyz": [0.0, -0.3, 0.6], "yaw_deg": 90}}])
    # the pad in front of the robot(s), 0.55 m from the (middle) base; the cubes 0.1 m apart
    # in an arc nearer the base, split left/right of the pad's middle
    pad_y = 0.15 if two else 0.25
    pad = {"name": "pack", "size": [length, 0.07, 0.01], "pose": {"xyz": [0.0, pad_y, 0.605]},
           "color": [0.1, 0.8, 0.3]}
    # the cubes start on an arc 0.42 m around their robot's base, between 30 and 150 degrees
    # (in front of it, nearer than the pad), split between the robots for N >= 6; there each
    # arc stops 20 degrees short of the other robot's side, so that the two arcs' inner cubes
    # stand 0.26 m apart (at 30 and 150 degrees they met 7 cm apart, too close for either
    # gripper: no cube there could be picked)
    bases = [(-0.4, -0.3), (0.4, -0.3)] if two else [(0.0, -0.3)]
    arcs = [(50.0, 150.0), (130.0, 30.0)] if two else [(30.0, 150.0)]
    per = [list(range(i, n, len(bases))) for i in range(len(bases))]
    starts = [(0.0, 0.0)] * n
    for (bx, by), (a0, a1), idx in zip(bases, arcs, per):
        for j, i in enumerate(idx):
            th = math.radians(a0 + (a1 - a0) * j / max(1, len(idx) - 1))
            starts[i] = (bx + 0.42 * math.cos(th), by + 0.42 * math.sin(th))
    objects = [{"name": f"c{i}", "kind": "block", "size": [_CUBE] * 3, "init_parent": "table",
                "init_pose": {"at": [round(x, 4), round(y, 4)]},
                "color": [0.9, 0.2 + 0.08 * i, 0.2]} for i, (x, y) in enumerate(starts)]
    d = _lab_scene([pad])
    d["robots"] = robots
    d["settings"] = {"placement": "centre", "collision_margin": _PACK_MARGIN}
    d["actions"] = {"pick": {}, "place": {"targets": ["pack", "table"]},
                    **({"handover": {}} if two else {})}
    d.update({
        "name": f"packed_{n}",
        "description": (f"Tight packing: {n} cubes of 5 cm onto a pad that fits their centres "
                        f"only in one row, 1 cm apart ({'two Pandas' if two else 'one Panda'})."),
        "objects": objects,
        "goal": {"parents": {f"c{i}": "pack" for i in range(n)}},
    })
    return problem_from_dict(d, source=f"<packed_problem({n})>")


def scalability_names() -> list[str]:
    """Names of the family members: ``tower_4 .. tower_32``, ``cluttered_1 .. cluttered_6``,
    ``packed_3 .. packed_8``."""
    return ([f"tower_{n}" for n in TOWER_SIZES] + [f"cluttered_{n}" for n in CLUTTER_SIZES]
            + [f"packed_{n}" for n in PACKED_SIZES])


def scalability_problem(name: str) -> Problem:
    """The family member of that name (see :func:`scalability_names`)."""
    kind, _, num = name.rpartition("_")
    if num.isdigit():
        if kind == "tower":
            return tower_problem(int(num))
        if kind == "cluttered":
            return cluttered_table_problem(int(num))
        if kind == "packed" and int(num) in PACKED_SIZES:
            return packed_problem(int(num))
    raise InputError(f"unknown scalability problem (known: {', '.join(scalability_names())})",
                     field="name", value=name)


def write_family(directory: str | os.PathLike, fmt: str = "yaml") -> list[Path]:
    """Write every family member to ``directory/<name>.<fmt>`` (created if needed); returns the
    paths in :func:`scalability_names` order."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in scalability_names():
        p = out / f"{name}.{fmt}"
        dump_problem(scalability_problem(name), p, fmt=fmt)
        paths.append(p)
    return paths
