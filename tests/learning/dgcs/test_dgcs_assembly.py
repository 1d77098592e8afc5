"""DGCS Assembly (torch-free): the scene generator with its mobile Pandas, the keyframe NLP of
the fixed plan with its T joint, and the dataset items."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from ftamp.errors import InputError
from ftamp.learning.dgcs.generators import (ASSEMBLY_DIMS, ASSEMBLY_KEYS, assembly_item,
                                            assembly_sampling_problem, scene_from_vector,
                                            unflatten)
from ftamp.learning.dgcs.scenes import (ASSEMBLY_BASE_LIMITS, TableScene, assembly_problem_dict,
                                        sample_assembly_scene)

from dgcs_test_helpers import pixel


def test_assembly_scenes_are_seeded_and_give_mobile_pandas_and_the_t_joint():
    sc = sample_assembly_scene(np.random.default_rng(4))
    assert sc == sample_assembly_scene(np.random.default_rng(4))
    assert sc != sample_assembly_scene(np.random.default_rng(5))
    counts = set()
    for s in range(6):
        c = sample_assembly_scene(np.random.default_rng(s))
        counts.add(len(c.obstacles))
        assert c.obj.x < -0.3 and c.obj2.x > 0.3 and abs(c.goal.x) <= 0.1
    assert counts <= {3, 4, 5} and len(counts) > 1
    v = sc.to_vector()
    assert v.shape == (56,) and scene_from_vector(v) == sc
    tau = sc.tau()
    assert tau[1][pixel(sc.obj.x, sc.obj.y)] == 1 and tau[1][pixel(sc.obj2.x, sc.obj2.y)] == 1
    d = assembly_problem_dict(sc)
    assert [r["kind"] for r in d["robots"]] == ["mobile_panda", "mobile_panda"]
    assert d["plan"] == ["pick A Q A_init", "pick B W B_init", "place A Q goal", "place B W goal"]
    sp = assembly_sampling_problem(sc)
    assert tuple(sp.nlp.keys) == ASSEMBLY_KEYS
    assert [sp.nlp.variable(k).dim for k in ASSEMBLY_KEYS] == list(ASSEMBLY_DIMS)
    types = [f.ftype for f in sp.original.factors]
    assert types.count("RelPose") == 1 and types.count("PartialEqual") == 8
    # the robots' start is free (no Ref on Q_0, W_0): the bases are decision variables
    assert not [f for f in sp.original.factors if f.ftype == "Ref" and f.keys[0][0] in "QW"]
    q0 = sp.nlp.variable("Q_0")
    (x0, x1), (y0, y1) = ASSEMBLY_BASE_LIMITS[0]
    assert np.allclose(q0.lower[:2], [x0, y0]) and np.allclose(q0.upper[:2], [x1, y1])
    with pytest.raises(InputError, match="two blocks"):
        assembly_problem_dict(TableScene(sc.obj, sc.goal, sc.obstacles))
    with pytest.raises(InputError, match="49 or 56") as exc:
        scene_from_vector(v[:50])
    assert exc.value.field == "scene"
    with pytest.raises(InputError, match="obstacles_max <= 5") as exc:
        assembly_item(0, 1, obstacles_max=6)
    assert exc.value.field == "obstacles_max" and "6" in str(exc.value)


def _world(goal, x):
    """World 4x4 of a pose relative to the goal pad's centre frame."""
    Tg = np.eye(4)
    Tg[:3, :3] = pin.exp3(np.array([0.0, 0.0, goal.yaw]))
    Tg[:3, 3] = (goal.x, goal.y, 0.61)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = pin.exp3(x[3:6]), x[:3]
    return Tg @ T


def test_an_assembly_item_solves_into_a_t_on_the_pad_with_one_base_per_robot():
    item = assembly_item(0, 7, attempts=1, n_solutions=1)
    assert item is not None and item["x"].shape == (124,) and item["scene"].shape == (56,)
    sc = scene_from_vector(item["scene"])
    assert np.array_equal(item["tau"], sc.tau())
    sp = assembly_sampling_problem(sc)
    vals = unflatten(item["x"], ASSEMBLY_KEYS, ASSEMBLY_DIMS)
    assert sp.check(vals, 1e-3).ok
    # the T, in the world: B's long axis perpendicular to A's, B's centre beside A's +x face
    A, B = _world(sc.goal, vals["A_3"]), _world(sc.goal, vals["B_4"])
    assert abs(A[:3, 1] @ B[:3, 1]) < 1e-3
    p = A[:3, :3].T @ (B[:3, 3] - A[:3, 3])
    assert abs(p[0] - (sc.obj.sx / 2 + 0.011 + sc.obj2.sy / 2)) < 1e-3
    assert abs(p[1]) <= max(0.0, (sc.obj.sy - sc.obj2.sx) / 2) + 1e-3
    assert abs(A[2, 3] - (0.62 + sc.obj.sz / 2)) < 1e-3 and abs(B[2, 3] - (0.62 + sc.obj2.sz / 2)) < 1e-3
    # each mobile base stays where it is over the plan, inside its limits
    for r, (xl, yl) in zip("QW", ASSEMBLY_BASE_LIMITS):
        bases = np.array([vals[f"{r}_{k}"][:3] for k in range(5)])
        assert np.abs(bases - bases[0]).max() < 1e-3
        assert xl[0] - 1e-6 <= bases[0, 0] <= xl[1] + 1e-6 and yl[0] - 1e-6 <= bases[0, 1] <= yl[1] + 1e-6
    again = assembly_item(0, 7, attempts=1, n_solutions=1)
    assert all(np.array_equal(item[k], again[k]) for k in item)


def test_the_assembly_dataset_is_deterministic_and_extends_to_the_same_items(tmp_path):
    """``ftamp dataset dgcs_assembly``: one item, extended to two, holds what two at once hold."""
    from ftamp.cli import main
    from ftamp.learning.datasets import generate, open_dataset

    params = ["--param", "attempts=1", "--param", "n_solutions=1"]
    a, b = tmp_path / "a", tmp_path / "b"
    for n in ("1", "2"):
        assert main(["dataset", "dgcs_assembly", "--n", n, "--out", str(a), "--workers", "1",
                     "--chunk", "1", "-q"] + params) == 0
    generate("dgcs_assembly", 2, b, seed=0, chunk=1, workers=1,
             params={"attempts": 1, "n_solutions": 1})
    da, db = open_dataset(a, expect="dgcs_assembly/v1"), open_dataset(b)
    assert len(da) == len(db) == 2 and da.content_hash == db.content_hash
    for (ia, xa), (ib, xb) in zip(da, db):
        assert ia == ib and all(np.array_equal(xa[k], xb[k]) for k in xa)
        sp = assembly_sampling_problem(scene_from_vector(xa["scene"]))
        assert sp.check(unflatten(xa["x"], ASSEMBLY_KEYS, ASSEMBLY_DIMS), 1e-3).ok
