"""rai's ``NLP_Sampler`` (package ``robotic`` 0.4.2) on a factored NLP: a peer *sampler*.

PyPI's ``optsam`` 0.1.1 (the rai group's "Optimization and Sampling Library") is a re-export of
``robotic``'s ``NLP``, ``NLP_Solver`` and ``NLP_Sampler``: the sampler below is the same
compiled code. (``optsam`` itself declares ``Requires-Python >=3.12`` and does not install on
this project's Python 3.11; ``robotic`` does.)

The NLP is handed over as an ``NLP_Factory``: dimension, box bounds, one ``OT.eq`` type per
equality row and one ``OT.ineq`` per inequality row (cost rows are dropped: sampling is about
feasibility), and a callback returning the residuals and their *dense* Jacobian, evaluated by
our :class:`~ftamp.nlp.peers.flat.FlatNLP`. The sampler draws its seeds uniformly within the
bounds (``seedMethod="uni"``), so every variable needs a finite box: where a variable has no
finite bound, the box is ``init_center ± init_scale`` — the same ambient box our own sampler
draws its initial guesses from. rai's random generator is seeded (``ry.rnd_seed``) on
construction from the given seed, so a sampler with the same seed repeats its samples (rai's
generator is global: two samplers used interleaved share it).

A returned point is only rai's answer: :meth:`RaiNLPSampler.sample` verifies it with our
assembly (``max_violation``), never trusting rai's own ``feasible`` flag (whose error
threshold, 0.01 summed over features, is looser than our solver tolerance).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import robotic as ry

from ftamp.errors import InputError
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.peers.flat import FlatNLP
from ftamp.nlp.values import Values

__all__ = ["RaiNLPSampler", "RaiSample", "ambient_box", "DEFAULT_SAMPLER_OPTIONS"]

#: ``NLP_Sampler.setOptions`` used here: rai's defaults (50 downhill steps, slack steps ≤ 0.1), quiet
DEFAULT_SAMPLER_OPTIONS = {"verbose": 0}


def ambient_box(nlp: FactoredNLP) -> tuple[Values, Values]:
    """Per variable: its bounds where finite, else ``init_center ± init_scale``."""
    lo, hi = Values(), Values()
    for v in nlp.variables:
        lo[v.key] = np.where(np.isfinite(v.lower), v.lower, v.init_center - v.init_scale)
        hi[v.key] = np.where(np.isfinite(v.upper), v.upper, v.init_center + v.init_scale)
    return lo, hi


@dataclass(frozen=True)
class RaiSample:
    """One ``NLP_Sampler.sample()`` call."""

    values: Values = field(repr=False)  #: the returned point (clipped to the box)
    max_violation: float                #: our assembly's max violation there
    rai_feasible: bool                  #: rai's own verdict (not trusted)
    evaluations: int                    #: evaluations of the NLP during the call
    time_s: float


class RaiNLPSampler:
    """rai's ``NLP_Sampler`` on ``nlp``'s constraint rows within its ambient box."""

    def __init__(self, nlp: FactoredNLP, seed: int = 0, options: dict | None = None):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise InputError("the seed must be a non-negative integer", field="seed", value=seed)
        lo, hi = ambient_box(nlp)
        centre = Values({k: 0.5 * (lo[k] + hi[k]) for k in nlp.keys})
        self.flat = FlatNLP(nlp, centre)
        f = self.flat
        self.lower = f.asm.to_vector(lo)
        self.upper = f.asm.to_vector(hi)
        self._rows = np.concatenate([f.eq, f.ineq]).astype(int)
        self._nlp = ry.NLP_Factory()
        self._nlp.setDimension(int(f.n))
        self._nlp.setBounds(self.lower.astype(float), self.upper.astype(float))
        self._nlp.setTypes([ry.OT.eq] * f.eq.size + [ry.OT.ineq] * f.ineq.size)
        self._nlp.setEvalCallback(self._evaluate)
        self.options = {**DEFAULT_SAMPLER_OPTIONS, **(options or {})}
        # rai's generator takes seeds 0 and 1 alike and gives neighbouring seeds correlated
        # first draws: it gets a seed drawn from ours
        ry.rnd_seed(int(np.random.default_rng([int(seed), 4]).integers(2, 2**31 - 1)))
        self._sampler = ry.NLP_Sampler(self._nlp)
        try:
            self._sampler.setOptions(**self.options)
        except TypeError as e:
            raise InputError(f"rai's NLP_Sampler refuses these options: {e}",
                             field="options", value=sorted(self.options)) from None

    def _evaluate(self, x):
        x = np.asarray(x, dtype=float).reshape(-1)
        r, _ = self.flat.evaluate(x, jac=True)
        J = self.flat.jacobian_dense(x)
        return r[self._rows].copy(), np.ascontiguousarray(J[self._rows])

    def sample(self) -> RaiSample:
        t0 = time.perf_counter()
        e0 = self.flat.evaluations
        ret = self._sampler.sample()
        x = np.clip(np.asarray(ret.x, dtype=float).reshape(-1), self.lower, self.upper)
        _, viol = self.flat.verify(x)
        return RaiSample(self.flat.to_values(x), float(viol.max), bool(ret.feasible),
                         self.flat.evaluations - e0, time.perf_counter() - t0)
