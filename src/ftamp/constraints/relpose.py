"""Relative pose of two boxes resting on the same support: the T joint of an assembly.

:class:`TJoint` (type ``RelPose``, the thesis' *Relpose*, ch. 8 "Assembly") relates two pose
variables ``a = [t_a, ω_a]`` and ``b = [t_b, ω_b]`` expressed in the same frame (both relative
to the support they rest on, z up, as :class:`~ftamp.constraints.placement.PlaceOn` keeps them
upright on it). The *bar* a and the *stem* b form a T: b's long axis (its local y) is
perpendicular to a's long axis (a's local y), b's centre lies on a's +x side at the distance
``a_x/2 + gap + b_y/2`` (b's end face parallel to a's side face, ``gap`` apart) and b's end face
lies within a's side face: ``|p_y| ≤ max(0, (a_y - b_x)/2)``, with ``p = R_aᵀ (t_b - t_a)`` the
stem's centre in the bar's frame. Rows (MIXED, 2 eq + 2 ineq)::

    [ (R_a e_y)·(R_b e_y),  p_x - (a_x/2 + gap + b_y/2),  p_y - w,  -p_y - w ]

The first row allows the stem either way round (a box is symmetric under a half turn about z).
Heights are not constrained here: resting on the same support fixes both.
"""

from __future__ import annotations

import numpy as np

from ftamp.constraints._rot import rot_and_jr, rotated_axis, rotated_axis_inverse
from ftamp.errors import InputError
from ftamp.nlp.factor import Factor, Kind

__all__ = ["TJoint"]

_EY = np.array([0.0, 1.0, 0.0])


class TJoint(Factor):
    ftype = "RelPose"
    __slots__ = ("bar_size", "stem_size", "gap", "entities")

    def __init__(self, key_bar: str, key_stem: str, bar_size, stem_size, gap: float,
                 entities: tuple[str, str] = ("", ""), name: str | None = None):
        for field, size in (("bar_size", bar_size), ("stem_size", stem_size)):
            v = np.asarray(size, dtype=float).reshape(-1)
            if v.size != 3 or not np.all(np.isfinite(v)) or np.any(v <= 0):
                raise InputError("a T joint's box needs three positive sizes", field=field,
                                 value=np.asarray(size).tolist())
        if not (np.isfinite(gap) and gap >= 0):
            raise InputError("a T joint's gap must be >= 0", field="gap", value=gap)
        self.bar_size = np.asarray(bar_size, dtype=float).reshape(3)
        self.stem_size = np.asarray(stem_size, dtype=float).reshape(3)
        self.gap = float(gap)
        self.entities = tuple(entities)
        super().__init__((key_bar, key_stem), Kind.MIXED, 4, name, n_eq=2)

    @property
    def distance(self) -> float:
        """The prescribed p_x: the stem's centre from the bar's centre along the bar's x."""
        return float(self.bar_size[0] / 2 + self.gap + self.stem_size[1] / 2)

    @property
    def slide(self) -> float:
        """The half-range w of p_y within which the stem's end face lies on the bar's side."""
        return float(max(0.0, (self.bar_size[1] - self.stem_size[0]) / 2))

    def expected_dims(self):
        return (6, 6)

    def label(self) -> tuple:
        return (self.ftype, "T") + self.entities

    def evaluate(self, xs, jac, ctx):
        a, b = xs
        Ra, Jra = rot_and_jr(a[3:6])
        Rb, Jrb = rot_and_jr(b[3:6])
        ya, Jya = rotated_axis(Ra, Jra, _EY)
        yb, Jyb = rotated_axis(Rb, Jrb, _EY)
        d = b[:3] - a[:3]
        p, Jpw = rotated_axis_inverse(Ra, Jra, d)
        w = self.slide
        r = np.array([ya @ yb, p[0] - self.distance, p[1] - w, -p[1] - w])
        if not jac:
            return r, None
        Ja, Jb = np.zeros((4, 6)), np.zeros((4, 6))
        Ja[0, 3:] = yb @ Jya
        Jb[0, 3:] = ya @ Jyb
        for row, i, s in ((1, 0, 1.0), (2, 1, 1.0), (3, 1, -1.0)):
            Ja[row, :3] = -s * Ra.T[i]
            Ja[row, 3:] = s * Jpw[i]
            Jb[row, :3] = s * Ra.T[i]
        return r, [Ja, Jb]
