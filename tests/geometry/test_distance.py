import numpy as np
import pinocchio as pin
import pytest

from ftamp.geometry import (
    Box, Capsule, Cylinder, Sphere, capsule_box_distances, pose_vec_to_matrix, signed_distance,
    sphere_box_distances, sphere_sphere_distances,
)


def _T(t, w=(0.0, 0.0, 0.0)):
    return pose_vec_to_matrix(np.concatenate([t, w]))


def _twisted(T, xi):
    """Apply a world-aligned twist (v, w) at the body origin: t += v, R <- exp3(w) R."""
    T2 = T.copy()
    T2[:3, :3] = pin.exp3(xi[3:]) @ T[:3, :3]
    T2[:3, 3] = T[:3, 3] + xi[:3]
    return T2


def test_overlapping_boxes_sign_and_normal():
    A, B = Box((1, 1, 1)), Box((1, 1, 1))
    r = signed_distance(A, np.eye(4), B, _T([0.8, 0.1, 0.0]))
    assert r.d == pytest.approx(-0.2, abs=1e-6)
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(r.p_b - r.p_a, r.d * r.normal, atol=1e-6)
    r = signed_distance(A, np.eye(4), B, _T([-0.8, 0.1, 0.0]))
    np.testing.assert_allclose(r.normal, [-1, 0, 0], atol=1e-6)
    r = signed_distance(A, np.eye(4), B, _T([2.0, 0.3, 0.0]))
    assert r.d == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-6)


def test_sphere_in_box():
    A, s = Box((1, 1, 1)), Sphere(0.1)
    r = signed_distance(A, pin.SE3.Identity(), s, _T([0.3, 0.1, 0.0]))
    assert r.d == pytest.approx(-0.3, abs=1e-6)
    np.testing.assert_allclose(r.normal, [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(r.p_a, [0.5, 0.1, 0.0], atol=1e-6)
    np.testing.assert_allclose(r.p_b, [0.2, 0.1, 0.0], atol=1e-6)
    # reversed order flips the normal, keeps d
    r2 = signed_distance(s, _T([0.3, 0.1, 0.0]), A, np.eye(4))
    assert r2.d == pytest.approx(-0.3, abs=1e-6)
    np.testing.assert_allclose(r2.normal, [-1, 0, 0], atol=1e-6)


PAIRS = [
    (Box((0.3, 0.2, 0.1)), Box((0.2, 0.2, 0.2))),
    (Capsule(0.3, 0.05), Box((0.4, 0.3, 0.1))),
    (Box((0.4, 0.3, 0.1)), Sphere(0.08)),
    (Capsule(0.2, 0.05), Capsule(0.3, 0.04)),
    (Cylinder(0.2, 0.05), Box((0.3, 0.3, 0.3))),
]


@pytest.mark.parametrize("pair", PAIRS, ids=lambda p: f"{type(p[0]).__name__}-{type(p[1]).__name__}")
@pytest.mark.parametrize("sep", [0.25, -0.04], ids=["separated", "penetrating"])
def test_coal_gradients_fd(pair, sep):
    A, B = pair
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(40):
        TA = _T(rng.normal(scale=0.1, size=3), rng.normal(size=3))
        TB = _T(np.zeros(3), rng.normal(size=3))
        # place B along a random direction so that the distance is about `sep`
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        TB[:3, 3] = TA[:3, 3] + u * 0.3
        r0 = signed_distance(A, TA, B, TB)
        TB[:3, 3] += u * (sep - r0.d)
        r = signed_distance(A, TA, B, TB)
        if np.sign(r.d) != np.sign(sep) or abs(r.d) < 0.01:
            continue
        ga, gb = r.twist_gradients(TA[:3, 3], TB[:3, 3])
        eps = 1e-5
        for body, g in (("a", ga), ("b", gb)):
            fd = np.zeros(6)
            for i in range(6):
                xi = np.zeros(6)
                xi[i] = eps
                if body == "a":
                    fp = signed_distance(A, _twisted(TA, xi), B, TB).d
                    fm = signed_distance(A, _twisted(TA, -xi), B, TB).d
                else:
                    fp = signed_distance(A, TA, B, _twisted(TB, xi)).d
                    fm = signed_distance(A, TA, B, _twisted(TB, -xi)).d
                fd[i] = (fp - fm) / (2 * eps)
            np.testing.assert_allclose(g, fd, atol=2e-3)
        checked += 1
        if checked >= 8:
            break
    assert checked >= 5


def _rand_rot(rng, n):
    return np.stack([pin.exp3(w) for w in rng.normal(size=(n, 3))])


def test_sphere_box_batch_matches_coal_and_fd():
    rng = np.random.default_rng(2)
    n = 300
    R = _rand_rot(rng, n)
    t = rng.normal(scale=0.2, size=(n, 3))
    h = rng.uniform(0.05, 0.3, size=(n, 3))
    c = t + rng.normal(scale=0.3, size=(n, 3))
    r = rng.uniform(0.01, 0.1, size=n)
    res = sphere_box_distances(R, t, h, c, r)
    assert (res.d < 0).sum() > 30 and (res.d > 0).sum() > 30
    for i in range(n):
        TA = np.eye(4)
        TA[:3, :3], TA[:3, 3] = R[i], t[i]
        ref = signed_distance(Box(tuple(2 * h[i])), TA, Sphere(r[i]), _T(c[i]))
        assert res.d[i] == pytest.approx(ref.d, abs=1e-6)
        if abs(ref.d) > 1e-3:
            np.testing.assert_allclose(res.normal[i], ref.normal, atol=1e-4)
            np.testing.assert_allclose(res.p_a[i], ref.p_a, atol=1e-5)
            np.testing.assert_allclose(res.p_b[i], ref.p_b, atol=1e-5)
    # finite differences of the (exact) batch function, both bodies, all pairs at once
    eps = 1e-7
    for i in range(6):
        xi = np.zeros(6)
        xi[i] = eps
        Rp = pin.exp3(xi[3:]) @ R
        Rm = pin.exp3(-xi[3:]) @ R
        fd_a = (sphere_box_distances(np.einsum("ij,njk->nik", pin.exp3(xi[3:]), R), t + xi[:3], h, c, r).d
                - sphere_box_distances(np.einsum("ij,njk->nik", pin.exp3(-xi[3:]), R), t - xi[:3], h, c, r).d) / (2 * eps)
        np.testing.assert_allclose(res.grad_a[:, i], fd_a, atol=1e-5)
        if i < 3:
            fd_b = (sphere_box_distances(R, t, h, c + xi[:3], r).d
                    - sphere_box_distances(R, t, h, c - xi[:3], r).d) / (2 * eps)
            np.testing.assert_allclose(res.grad_b[:, i], fd_b, atol=1e-5)
    np.testing.assert_array_equal(res.grad_b[:, 3:], 0.0)


def test_sphere_box_broadcast_one_box():
    h = np.array([0.2, 0.1, 0.05])
    c = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])
    res = sphere_box_distances(np.eye(3), np.zeros(3), h, c, 0.05)
    np.testing.assert_allclose(res.d, [0.4, -0.1, 0.05])
    np.testing.assert_allclose(res.normal, [[0, 0, 1], [0, 0, 1], [1, 0, 0]])


def test_sphere_sphere_batch():
    rng = np.random.default_rng(3)
    ca, cb = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    ra, rb = rng.uniform(0.1, 0.5, 50), rng.uniform(0.1, 0.5, 50)
    res = sphere_sphere_distances(ca, ra, cb, rb)
    for i in range(50):
        ref = signed_distance(Sphere(ra[i]), _T(ca[i]), Sphere(rb[i]), _T(cb[i]))
        assert res.d[i] == pytest.approx(ref.d, abs=1e-8)
        np.testing.assert_allclose(res.normal[i], ref.normal, atol=1e-6)
    eps = 1e-7
    for k in range(3):
        e = np.zeros(3)
        e[k] = eps
        fd = (sphere_sphere_distances(ca, ra, cb + e, rb).d - sphere_sphere_distances(ca, ra, cb - e, rb).d) / (2 * eps)
        np.testing.assert_allclose(res.grad_b[:, k], fd, atol=1e-6)
        fd = (sphere_sphere_distances(ca + e, ra, cb, rb).d - sphere_sphere_distances(ca - e, ra, cb, rb).d) / (2 * eps)
        np.testing.assert_allclose(res.grad_a[:, k], fd, atol=1e-6)


def test_capsule_box_batch_matches_coal_and_fd():
    rng = np.random.default_rng(4)
    n = 300
    R = _rand_rot(rng, n)
    t = rng.normal(scale=0.2, size=(n, 3))
    h = rng.uniform(0.05, 0.3, size=(n, 3))
    Rc = _rand_rot(rng, n)
    c = t + rng.normal(scale=0.35, size=(n, 3))
    L = rng.uniform(0.0, 0.4, n)
    r = rng.uniform(0.02, 0.08, n)
    res = capsule_box_distances(R, t, h, Rc, c, L, r)
    n_pen = 0
    for i in range(n):
        TA = np.eye(4)
        TA[:3, :3], TA[:3, 3] = R[i], t[i]
        TB = np.eye(4)
        TB[:3, :3], TB[:3, 3] = Rc[i], c[i]
        ref = signed_distance(Box(tuple(2 * h[i])), TA, Capsule(L[i], r[i]), TB)
        if ref.d >= 0:
            assert res.d[i] == pytest.approx(ref.d, abs=1e-5)
        else:
            n_pen += 1
            assert res.d[i] < 1e-6 and res.d[i] >= ref.d - 1e-5  # sign right, depth not over-estimated
    assert n_pen > 20
    eps = 1e-6
    for i in range(6):
        xi = np.zeros(6)
        xi[i] = eps
        Ep, Em = pin.exp3(xi[3:]), pin.exp3(-xi[3:])
        fd_a = (capsule_box_distances(np.einsum("ij,njk->nik", Ep, R), t + xi[:3], h, Rc, c, L, r).d
                - capsule_box_distances(np.einsum("ij,njk->nik", Em, R), t - xi[:3], h, Rc, c, L, r).d) / (2 * eps)
        fd_b = (capsule_box_distances(R, t, h, np.einsum("ij,njk->nik", Ep, Rc), c + xi[:3], L, r).d
                - capsule_box_distances(R, t, h, np.einsum("ij,njk->nik", Em, Rc), c - xi[:3], L, r).d) / (2 * eps)
        sep = res.d > 1e-4
        # separated: the distance is smooth, gradients must match everywhere
        np.testing.assert_allclose(res.grad_a[sep, i], fd_a[sep], atol=1e-4)
        np.testing.assert_allclose(res.grad_b[sep, i], fd_b[sep], atol=1e-4)
        # penetrating: the box SDF is piecewise linear inside, the deepest segment point often
        # sits on a kink (medial axis) where only a subgradient exists; most still match
        ok = (np.abs(res.grad_a[:, i] - fd_a) < 1e-3) & (np.abs(res.grad_b[:, i] - fd_b) < 1e-3)
        assert ok[~sep].mean() > 0.5
