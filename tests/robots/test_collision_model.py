import coal
import numpy as np
import pinocchio as pin
import pytest

from ftamp.geometry import Box, Sphere, capsule_box_distances, pose_vec_to_matrix, signed_distance
from ftamp.robots import fit_capsule, mobile_panda, panda, segment_distances

TOL = 1e-6  # containment tolerance (m): the radii carry >= 0.5 mm margin already


@pytest.fixture(scope="module")
def arm():
    return panda("arm", pose_vec_to_matrix(np.array([0.2, 0.1, 0.0, 0.0, 0.0, 0.4])))


def _surface_points(robot, rng, per_triangle=3):
    """Mesh vertices plus random points on every triangle, per link, in joint frames."""
    out = {}
    for go in robot.collision_model.geometryObjects:
        g = go.geometry
        M = go.placement
        if isinstance(g, coal.BVHModelBase):
            V = np.array(g.vertices())
            tris = np.array([[g.tri_indices(i)[k] for k in range(3)] for i in range(g.num_tris)])
            w = rng.dirichlet(np.ones(3), size=(len(tris), per_triangle))
            S = np.einsum("tpk,tkd->tpd", w, V[tris]).reshape(-1, 3)
            P = np.vstack([V, S])
        else:  # box: corners and random points on its faces
            h = np.asarray(g.halfSide)
            u = rng.uniform(-1, 1, size=(200, 3))
            u[np.arange(200), rng.integers(0, 3, 200)] = rng.choice([-1, 1], 200)
            corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)])
            P = np.vstack([u, corners]) * h
        Pj = P @ np.asarray(M.rotation).T + np.asarray(M.translation)
        link = robot.model.frames[go.parentFrame].name
        out.setdefault(link, []).append((go.parentJoint, Pj))
    return out


@pytest.mark.parametrize("make", [lambda: panda("a", pose_vec_to_matrix(np.array([0.2, 0.1, 0.0, 0.0, 0.0, 0.4]))),
                                  lambda: mobile_panda("m")], ids=["panda", "mobile_panda"])
def test_capsules_contain_link_meshes(make):
    robot = make()
    rng = np.random.default_rng(0)
    pts = _surface_points(robot, rng)
    assert set(pts) == {b.link for b in robot.collision_bodies}
    for _ in range(6):
        q = robot.random_configuration(rng)
        kin = robot.fk(q)
        data = robot.data
        pos, rot = kin.collision_poses()
        for link, chunks in pts.items():
            idx = [i for i, b in enumerate(robot.collision_bodies) if b.link == link]
            for jid, P in chunks:
                Pw = P @ np.asarray(data.oMi[jid].rotation).T + np.asarray(data.oMi[jid].translation)
                inside = np.zeros(len(Pw), dtype=bool)
                for i in idx:
                    shape = robot.collision_bodies[i].shape
                    if isinstance(shape, Box):   # the hand and the fingers
                        local = (Pw - pos[i]) @ rot[i]
                        inside |= np.all(np.abs(local) <= np.asarray(shape.size) / 2 + TOL, axis=1)
                        continue
                    a = pos[i] - 0.5 * shape.length * rot[i][:, 2]
                    b = pos[i] + 0.5 * shape.length * rot[i][:, 2]
                    inside |= segment_distances(Pw, a, b) <= shape.radius + TOL
                assert inside.all(), f"{link}: {np.sum(~inside)} of {len(Pw)} points outside"


def test_shape_count_and_pairs(arm):
    assert 10 <= len(arm.collision_bodies) <= 15
    joints = [arm.model.frames[f].parentJoint for f in arm._body_frame_ids]
    parents = list(arm.model.parents)
    for i, j in arm.self_collision_pairs:
        ji, jj = joints[i], joints[j]
        assert ji != jj and parents[ji] != jj and parents[jj] != ji  # never same/adjacent
    names = {(arm.collision_bodies[i].name, arm.collision_bodies[j].name) for i, j in arm.self_collision_pairs}
    assert ("panda_link0", "panda_link3") in names
    assert ("panda_link2", "panda_hand") in names
    assert ("panda_link6", "panda_hand") not in names  # adjacent joints
    assert ("panda_hand", "panda_leftfinger") not in names  # same (locked) joint
    # every kept pair is separated at the reference configuration
    pos, rot = arm.fk(arm.home).collision_poses()
    for i, j in arm.self_collision_pairs:
        Ti, Tj = np.eye(4), np.eye(4)
        Ti[:3, :3], Ti[:3, 3] = rot[i], pos[i]
        Tj[:3, :3], Tj[:3, 3] = rot[j], pos[j]
        assert signed_distance(arm.collision_bodies[i].shape, Ti, arm.collision_bodies[j].shape, Tj).d > 0


def test_collision_jacobians_fd(arm):
    rng = np.random.default_rng(1)
    q = arm.random_configuration(rng)
    pos, rot, J = arm.fk(q).collision_jacobians()
    assert J.shape == (len(arm.collision_bodies), 6, 7)
    eps = 1e-6
    for k in range(7):
        e = np.zeros(7)
        e[k] = eps
        pp, rp = arm.fk(q + e).collision_poses()
        pm, rm = arm.fk(q - e).collision_poses()
        np.testing.assert_allclose(J[:, :3, k], (pp - pm) / (2 * eps), atol=1e-7)
        w = np.stack([pin.log3(a @ b.T) for a, b in zip(rp, rm)]) / (2 * eps)
        np.testing.assert_allclose(J[:, 3:, k], w, atol=1e-7)


def test_capsule_box_gradient_through_robot_jacobian(arm):
    """Chain rule: d(link capsule, box) w.r.t. q = grad_b · J_body, checked by FD."""
    rng = np.random.default_rng(2)
    box_T = pose_vec_to_matrix(np.array([0.6, 0.2, 0.4, 0.3, 0.1, 0.2]))
    h = np.array([0.1, 0.15, 0.05])
    caps = [i for i, b in enumerate(arm.collision_bodies) if not isinstance(b.shape, Box)]
    L = np.array([arm.collision_bodies[i].shape.length for i in caps])
    r = np.array([arm.collision_bodies[i].shape.radius for i in caps])

    def dist(q):
        pos, rot = arm.fk(q).collision_poses()
        return capsule_box_distances(box_T[:3, :3], box_T[:3, 3], h, rot[caps], pos[caps], L, r)

    q = arm.home + 0.1 * rng.normal(size=7)
    res = dist(q)
    _, _, J = arm.fk(q).collision_jacobians()
    J = J[caps]
    g = np.einsum("ni,nij->nj", res.grad_b, J)
    eps = 1e-6
    fd = np.stack([(dist(q + e).d - dist(q - e).d) / (2 * eps) for e in np.eye(7) * eps], axis=1)
    sep = res.d > 1e-3
    assert sep.sum() >= 5
    np.testing.assert_allclose(g[sep], fd[sep], atol=1e-5)


def test_fit_capsule_contains_points():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(200, 3)) * [0.2, 0.05, 0.05]
    a, b, rad = fit_capsule(P)
    assert np.all(segment_distances(P, a, b) <= rad)
    assert rad < 0.2  # elongated cloud -> along the long axis


def test_mesh_distances(arm):
    q = arm.home
    tcp = arm.fk(q).frame_matrix("panda_hand_tcp")
    far = pose_vec_to_matrix(np.array([3.0, 3.0, 3.0, 0, 0, 0]))
    res = arm.mesh_distances(q, [(Box((0.04, 0.04, 0.04)), tcp), (Sphere(0.05), far)])
    assert res.d.shape == (17, 2)
    assert res.min_distance()[1] > 3.0
    fingers = [i for i, l in enumerate(res.links) if "finger" in l]
    # a 4 cm cube at the TCP sits between the open fingers (8 cm apart): separated, close
    assert 0.0 < res.d[fingers, 0].min() < 0.03
    inside = arm.mesh_distances(q, [(Box((0.1, 0.1, 0.1)), tcp)])
    assert inside.d[fingers, 0].min() < 0.0
    # the same distance for a mesh as a direct coal query of that geometry
    hand = res.geometry_names.index("panda_hand_0")
    assert res.links[hand] == "panda_hand"


def test_capsules_are_conservative_against_meshes(arm):
    """At random q and box poses, capsule distance <= mesh distance (up to GJK tolerance)."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = arm.random_configuration(rng)
        boxes = [(Box(tuple(rng.uniform(0.05, 0.3, 3))),
                  pose_vec_to_matrix(np.concatenate([rng.normal(scale=0.4, size=3) + [0.3, 0, 0.4],
                                                     rng.normal(size=3)])))
                 for _ in range(4)]
        mesh = arm.mesh_distances(q, boxes)
        pos, rot = arm.fk(q).collision_poses()
        for bi, body in enumerate(arm.collision_bodies):
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = rot[bi], pos[bi]
            rows = [i for i, l in enumerate(mesh.links) if l == body.link]
            for k, (shape, pose) in enumerate(boxes):
                dc = signed_distance(body.shape, T, shape, pose).d
                dm = mesh.d[rows, k].min()
                if dm > 0:
                    assert dc <= dm + 1e-5
                else:
                    assert dc < 1e-5


def test_mesh_distances_bound_far_pairs_and_keep_near_ones_exact(arm):
    """``exact_below``: entries the bounding spheres cannot rule out are coal's distances;
    the rest are lower bounds of them, all at least ``exact_below``."""
    from ftamp.geometry.shapes import Capsule

    rng = np.random.default_rng(7)
    hits = bounded = 0
    for _ in range(6):
        q = arm.random_configuration(rng)
        shapes = [(Box(tuple(rng.uniform(0.05, 1.5, 3))),
                   pose_vec_to_matrix(np.concatenate([rng.normal(scale=0.6, size=3) + [0.3, 0, 0.4],
                                                      rng.normal(size=3)]))),
                  (Sphere(0.05), pose_vec_to_matrix(np.r_[rng.normal(scale=0.5, size=3), 0, 0, 0])),
                  (Capsule(0.02, 0.3), pose_vec_to_matrix(np.r_[rng.normal(scale=0.5, size=3),
                                                                rng.normal(size=3)]))]
        exact = arm.mesh_distances(q, shapes).d
        fast = arm.mesh_distances(q, shapes, exact_below=0.05).d
        near = exact < 0.05
        assert np.allclose(fast[near], exact[near], atol=1e-9)
        far = ~np.isclose(fast, exact, atol=1e-9)
        assert np.all(fast[far] >= 0.05) and np.all(fast[far] <= exact[far] + 1e-9)
        hits += int(near.sum())
        bounded += int(far.sum())
    assert hits > 0 and bounded > 0
