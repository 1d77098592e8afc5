"""The reach bounds the collision rules cull pairs with: cached on the robot model itself,
read-only, and true bounds — no collision body gets farther from the base in any sampled
configuration."""

import numpy as np

from ftamp.geometry.shapes import bounding_radius
from ftamp.pntc.builder import body_reach_bounds, reach_bound


def test_reach_bounds_are_cached_model_properties(two_robot_domain):
    for ent in two_robot_domain.world.robots.values():
        m = ent.model
        assert m.body_reach_bounds is m.body_reach_bounds and m.reach_bound == m.reach_bound
        assert body_reach_bounds(m) is m.body_reach_bounds and reach_bound(m) == m.reach_bound
        assert not m.body_reach_bounds.flags.writeable and not m.base_origin.flags.writeable
        assert len(m.body_reach_bounds) == len(m.collision_bodies)
        assert not hasattr(m, "_body_reach") and not hasattr(m, "_reach_bound")


def test_no_body_reaches_past_its_bound(two_robot_domain):
    rng = np.random.default_rng(0)
    for ent in two_robot_domain.world.robots.values():
        m = ent.model
        radii = np.array([bounding_radius(b.shape) for b in m.collision_bodies])
        for _ in range(50):
            pos, _ = m.fk(m.random_configuration(rng)).collision_poses()
            d = np.linalg.norm(np.asarray(pos) - m.base_origin, axis=1) + radii
            assert np.all(d <= m.body_reach_bounds + 1e-9)
            assert np.all(d <= m.reach_bound + 1e-9)
