"""The Banana scenario's compacted keyframe graph (sample_banana_0..7) against the thesis'
(fig. banana-with-regrasp): the same variables and
factors up to the differences docs/sampling.md lists, one structure for all 8 instances."""

import functools

import pytest

from ftamp.benchmarks import named_problem
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.sampling import SamplingProblem

#: fig. banana-with-regrasp (the same copy as test_pruning.THESIS_GRAPHS["banana"])
THESIS_FACTORS = [("Kin", ["ta", "qa2", "p"]), ("Kin", ["tb", "qb1", "p", "ta2"]),
                  ("Kin", ["ta", "qa1"]), ("Kin", ["tb", "qb2", "ta2", "p"]),
                  ("Kin", ["ta2", "qx", "p"]), ("collision", ["qa1"]),
                  ("collision", ["qa2", "p"]), ("collision", ["qb2", "p", "ta2"]),
                  ("collision", ["qb1", "p", "ta2"]), ("collision", ["qx", "p"]),
                  ("Position", ["p"]), ("Grasp", ["ta"]), ("Grasp", ["ta2"]), ("Grasp", ["tb"])]

#: thesis variable id -> ours
OURS = {"p": "box_2", "ta": "box_1", "tb": "banana_4", "qa1": "W_1", "qa2": "W_2", "qx": "W_3",
        "qb1": "W_4", "qb2": "W_5", "ta2": "W_anchor_3"}


@functools.lru_cache(maxsize=None)
def problem(i: int) -> SamplingProblem:
    p = named_problem(f"sample_banana_{i}")
    return SamplingProblem.from_plan(domain_from_problem(p), list(p.plan), name=p.name)


def test_variables_are_the_thesis_ones_plus_the_goal_pose():
    s = problem(0).structure
    assert set(s.keys) == set(OURS.values()) | {"banana_5"}
    kinds = {v.key: (v.kind, v.dof) for v in s.variables}
    assert kinds["W_anchor_3"] == ("relative_pose", 6)       # t_q': the foot on the box
    assert all(kinds[f"W_{k}"] == ("robot_conf", 8) for k in range(1, 6))


def test_every_thesis_factor_has_its_counterpart():
    s = problem(0).structure
    ours = [(f.ftype, set(f.keys)) for f in s.factors]
    for ftype, keys in THESIS_FACTORS:
        mapped = {OURS[k] for k in keys}
        if ftype == "Kin":
            # the banana's place also reads its final pose (banana_5, fixed in the thesis)
            hit = [k for t, k in ours if t == "Kin" and mapped <= k <= mapped | {"banana_5"}]
        elif ftype == "collision":
            # ours at a keyframe after the climb also read the anchor and the held banana
            hit = [k for t, k in ours if t == "Collision" and mapped <= k]
        elif ftype == "Position":
            hit = [k for t, k in ours if t == "Pose" and k == mapped]
        else:  # Grasp: the touch grasps; t_q' is the foot standing on the box (Stand)
            hit = [k for t, k in ours if t in ("Grasp", "Pose") and k == mapped]
        assert hit, (ftype, keys)


def test_counts_and_one_family():
    s = problem(0).structure
    g = s.transition_graph()
    assert s.complete_transitions == 3 ** 10 - 2 ** 10 == 58025
    assert g.n_transitions == 2628
    # each placement of the box on the floor and each stance on it counted once
    rows = {f.name: f.n_eq for f in s.factors}
    assert rows["Pose(box_2 on floor)"] == 3 and rows["Pose(box_3 on floor)"] == 0
    assert rows["Stand(W_anchor_3 on box)"] == 3 and rows["Stand(W_anchor_4 on box)"] == 0
    sig = s.signature()
    assert all(problem(i).structure.signature() == sig for i in range(1, 8))


@pytest.mark.parametrize("i", range(8))
def test_the_box_must_be_moved_under_the_banana(i):
    """Out of reach twice: from where the robot stands at the start, and from the box's top
    where the box starts. The robot's two ends are never farther apart than its straight
    length (1.78 m, the sum of its joint offsets), so touching the banana with one end while
    the other stands there is impossible: the plan must move the box."""
    import numpy as np

    from ftamp.geometry.distance import signed_distance
    from ftamp.geometry.shapes import Box, Sphere

    p = named_problem(f"sample_banana_{i}")
    w = domain_from_problem(p).world
    ent = w.robots["W"]
    length = float(np.linalg.norm(ent.model.fk(np.zeros(8)).frame_matrix("foot_b")[:3, 3]
                                  - ent.anchor_pose[:3, 3]))
    assert length == pytest.approx(1.78)
    banana = w.objects["banana"]
    # from the start: a sphere of the robot's length around its standing end
    d0 = signed_distance(Sphere(length), ent.anchor_pose, banana.shape, banana.init_pose).d
    assert d0 > 0.05, d0
    # from the box where it starts: any point of its top face where the pad fits
    box = w.objects["box"]
    half = np.asarray(box.size) / 2 - max(ent.two_ended.pad) / 2
    top = box.init_pose.copy()
    top[:3, 3] = box.init_pose[:3, :3] @ np.array([0, 0, box.size[2] / 2]) + box.init_pose[:3, 3]
    face = Box((2 * half[0], 2 * half[1], 1e-6))
    # the face swept by the robot's length: distance(face, banana) > length
    d1 = signed_distance(face, top, banana.shape, banana.init_pose).d
    assert d1 > length + 0.03, (d1, length)
