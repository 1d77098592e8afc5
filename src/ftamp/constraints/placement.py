"""Stable placement of a box on a supporting box (a table top or another object).

``b = [t, ω]`` is the pose of the placed object in the frame of the support's centre (z up).
Rows: upright (object z ∥ support z: 2 eq), resting on the top face (height: 1 eq), and the
centre of the object inside the support's top face shrunk by ``inset`` (4 ineq). With
``inset=None`` the object's footprint must lie fully on the support (conservative).
"""

from __future__ import annotations

import numpy as np

from ftamp.constraints._rot import rot_and_jr, rotated_axis
from ftamp.nlp.factor import Factor, Kind

__all__ = ["PlaceOn"]


class PlaceOn(Factor):
    ftype = "Pose"
    __slots__ = ("obj_size", "support_size", "inset", "entity", "support")

    def __init__(self, key: str, obj_size, support_size, inset: float | None = 0.0,
                 entity: str = "", support: str = "", name: str | None = None):
        self.obj_size = np.asarray(obj_size, dtype=float)
        self.support_size = np.asarray(support_size, dtype=float)
        self.inset = inset
        self.entity = entity
        self.support = support
        super().__init__((key,), Kind.MIXED, 7, name, n_eq=3)

    def expected_dims(self):
        return (6,)

    def label(self) -> tuple:
        return ("Pose", "on", self.support)

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        t = x[:3]
        R, Jr = rot_and_jr(x[3:6])
        z, Jz = rotated_axis(R, Jr, np.array([0.0, 0.0, 1.0]))  # object z in support frame
        hs = self.support_size / 2
        ho = self.obj_size / 2
        if self.inset is None:
            lim = np.maximum(hs[:2] - np.max(ho[:2]), 0.0)
        else:
            lim = np.maximum(hs[:2] - self.inset, 0.0)
        r = np.array([z[0], z[1], t[2] - (hs[2] + ho[2]),
                      t[0] - lim[0], -t[0] - lim[0], t[1] - lim[1], -t[1] - lim[1]])
        if not jac:
            return r, None
        J = np.zeros((7, 6))
        J[0, 3:] = Jz[0]
        J[1, 3:] = Jz[1]
        J[2, 2] = 1.0
        J[3, 0], J[4, 0], J[5, 1], J[6, 1] = 1.0, -1.0, 1.0, -1.0
        return r, [J]
