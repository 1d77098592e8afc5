"""DGCS Pick and Place: the image τ, the scene generator and the dataset items (torch-free)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ftamp.learning.dgcs.generators import (PICK_PLACE_KEYS, flatten, pick_place_item,
                                            pick_place_sampling_problem, scene_from_vector,
                                            unflatten)
from ftamp.learning.dgcs.scenes import (CAMERA_HEIGHT, TAU_RES, TAU_SHAPE, Box2, TableScene,
                                        render_tau, sample_pick_place_scene)

from dgcs_test_helpers import pixel


def test_tau_channels_camera_and_axes():
    obj = Box2(0.2, 0.1, 0.0, 0.05, 0.10, 0.08)
    goal = Box2(-0.3, 0.3, 0.0, 0.2, 0.2, 0.02)
    post = Box2(0.0, 0.4, math.pi / 4, 0.05, 0.05, 0.25)
    tau = render_tau(obj, goal, [post])
    assert tau.shape == (4,) + TAU_SHAPE and tau.dtype == np.float32
    # masks: the footprints' areas in pixels, each at its place (rows along y, columns along x)
    assert abs(tau[1].sum() - 0.05 * 0.10 / TAU_RES**2) <= 12
    assert abs(tau[2].sum() - 0.2 * 0.2 / TAU_RES**2) <= 40
    assert abs(tau[3].sum() - 0.05 * 0.05 / TAU_RES**2) <= 12
    assert tau[1][pixel(0.2, 0.1)] == 1 and tau[1][pixel(0.1, 0.1)] == 0
    assert tau[2][pixel(-0.3, 0.3)] == 1 and tau[3][pixel(0.0, 0.4)] == 1
    # depth: camera 1 m above the table top, looking down
    assert tau[0][pixel(0.6, -0.2)] == np.float32(CAMERA_HEIGHT)
    assert np.isclose(tau[0][pixel(0.2, 0.1)], CAMERA_HEIGHT - 0.08)
    assert np.isclose(tau[0][pixel(0.0, 0.4)], CAMERA_HEIGHT - 0.25)
    # the post is turned 45°: a corner of its axis-aligned bounding square is outside it
    assert tau[3][pixel(0.0 + 0.024, 0.4 + 0.024)] == 0


def test_scenes_are_seeded_apart_and_valid():
    a = sample_pick_place_scene(np.random.default_rng(5))
    assert a == sample_pick_place_scene(np.random.default_rng(5))
    assert a != sample_pick_place_scene(np.random.default_rng(6))
    counts = set()
    for s in range(4):
        sc = sample_pick_place_scene(np.random.default_rng(s))
        counts.add(len(sc.obstacles))
        boxes = [sc.obj, sc.goal] + list(sc.obstacles)
        for i, b in enumerate(boxes):
            for c in boxes[i + 1:]:
                assert math.hypot(b.x - c.x, b.y - c.y) > b.radius + c.radius
        assert scene_from_vector(sc.to_vector()) == sc
        assert pick_place_sampling_problem(sc) is not None       # api.check passes
    assert counts <= {3, 4, 5} and len(counts) > 1


def test_an_item_holds_checked_diverse_solutions():
    item = pick_place_item(0, 11, attempts=3, n_solutions=3)
    assert item["tau"].shape == (4, 64, 128) and item["x"].shape == (26,)
    sols = item["solutions"]
    assert 1 <= len(sols) <= 3 and np.array_equal(sols[0], item["x"])
    assert item["rand"][1] == 3 and item["rand"][0] >= len(sols)
    sc = scene_from_vector(item["scene"])
    assert np.array_equal(item["tau"], sc.tau())
    sp = pick_place_sampling_problem(sc)
    assert tuple(sp.nlp.keys) == PICK_PLACE_KEYS
    for x in sols:
        assert sp.check(unflatten(x), 1e-3).ok
        assert np.array_equal(flatten(unflatten(x)), x)
    for i in range(len(sols)):
        for j in range(i):
            assert np.linalg.norm(sols[i] - sols[j]) > 0.05
    # deterministic in the seed
    again = pick_place_item(0, 11, attempts=3, n_solutions=3)
    assert all(np.array_equal(item[k], again[k]) for k in item)


def test_handover_scenes_put_the_block_and_the_goal_on_opposite_sides():
    from ftamp.learning.dgcs.generators import HANDOVER_KEYS, handover_sampling_problem
    from ftamp.learning.dgcs.scenes import HANDOVER_BASES, sample_handover_scene

    for s in range(3):
        sc = sample_handover_scene(np.random.default_rng(s))
        assert 3 <= len(sc.obstacles) <= 5
        assert sc.obj.x < HANDOVER_BASES[0][0] and sc.goal.x > HANDOVER_BASES[1][0]
    sp = handover_sampling_problem(sc)
    assert tuple(sp.nlp.keys) == HANDOVER_KEYS


@pytest.mark.slow
def test_a_handover_item_holds_checked_solutions():
    from ftamp.learning.dgcs.generators import (HANDOVER_DIMS, HANDOVER_KEYS, handover_item,
                                                handover_sampling_problem)

    item = handover_item(0, 3, attempts=2, n_solutions=2)
    assert item["x"].shape == (60,) and item["tau"].shape == (4, 64, 128)
    sp = handover_sampling_problem(scene_from_vector(item["scene"]))
    for x in item["solutions"]:
        assert sp.check(unflatten(x, HANDOVER_KEYS, HANDOVER_DIMS), 1e-3).ok
