import numpy as np
import pinocchio as pin
import pytest

from ftamp.errors import InvalidValueError
from ftamp.geometry import Box, Capsule, Cylinder, Sphere, aabb, pose_vec_to_matrix


def _surface_samples(shape, rng, n=4000):
    """Points on the surface of the shape in its local frame."""
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    if isinstance(shape, Box):
        h = np.asarray(shape.size) / 2
        pts = u / np.max(np.abs(u) / h, axis=1, keepdims=True)
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        return np.vstack([pts, corners])
    if isinstance(shape, Sphere):
        return shape.radius * u
    if isinstance(shape, Capsule):
        s = rng.uniform(-shape.length / 2, shape.length / 2, size=n)
        return shape.radius * u + np.outer(np.sign(u[:, 2]), [0, 0, shape.length / 2])
    if isinstance(shape, Cylinder):
        ang = rng.uniform(0, 2 * np.pi, n)
        z = rng.choice([-1, 1], n) * shape.length / 2
        return np.stack([shape.radius * np.cos(ang), shape.radius * np.sin(ang), z], axis=1)
    raise AssertionError


@pytest.mark.parametrize("shape", [Box((0.3, 0.2, 0.1)), Sphere(0.07), Capsule(0.3, 0.05),
                                   Cylinder(0.2, 0.06)])
def test_aabb_and_bounding_radius(shape):
    rng = np.random.default_rng(0)
    for _ in range(5):
        x = np.concatenate([rng.normal(size=3), rng.normal(size=3)])
        T = pose_vec_to_matrix(x)
        P = _surface_samples(shape, rng) @ T[:3, :3].T + T[:3, 3]
        lo, hi = aabb(shape, T)
        assert np.all(P >= lo - 1e-9) and np.all(P <= hi + 1e-9)
        # tight: the sampled extremes come close to the box faces
        assert np.all(P.min(0) - lo < 0.02) and np.all(hi - P.max(0) < 0.02)
        r = np.linalg.norm(P - T[:3, 3], axis=1)
        assert r.max() <= shape.bounding_radius + 1e-9
        assert r.max() >= shape.bounding_radius - 0.02


def test_coal_cached_and_dims():
    b = Box((0.3, 0.2, 0.1))
    assert b.to_coal() is Box((0.3, 0.2, 0.1)).to_coal()
    np.testing.assert_allclose(b.to_coal().halfSide, [0.15, 0.1, 0.05])
    c = Capsule(0.4, 0.05).to_coal()
    assert c.radius == pytest.approx(0.05) and c.halfLength == pytest.approx(0.2)
    cy = Cylinder(0.4, 0.05).to_coal()
    assert cy.radius == pytest.approx(0.05) and cy.halfLength == pytest.approx(0.2)
    assert Sphere(0.1).to_coal().radius == pytest.approx(0.1)
    assert Box((1, 2, 3)) == Box([1.0, 2.0, 3.0])
    assert hash(Box((1, 2, 3))) == hash(Box((1.0, 2.0, 3.0)))


def test_invalid_shapes():
    with pytest.raises(InvalidValueError, match=r"value \(1, 2\): box size needs 3 entries"):
        Box((1, 2))
    with pytest.raises(InvalidValueError, match="'radius', value -1: must be a positive finite number"):
        Sphere(-1)
    with pytest.raises(InvalidValueError, match=r"'length', value -0\.1: must be a finite number >= 0"):
        Capsule(-0.1, 0.1)
    with pytest.raises(InvalidValueError, match="'radius', value nan: must be a positive finite number"):
        Cylinder(0.1, float("nan"))
