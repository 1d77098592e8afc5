"""Transitions that sample: the computational operation ``x_{w'} = o_{w,w'}(x_w)``.

A transition ``w → w'`` solves, in feasibility mode (no cost), the subproblem made of the
factors inside ``w'`` that touch a new variable, with the variables of ``w`` fixed by
:class:`~ftamp.nlp.Ref` factors (which the solver's compaction substitutes as constants), from a
randomised initial guess of the new variables that covers their ambient space: uniform within
the bounds where a variable has finite bounds (robot joint limits), uniform in
``init_center ± init_scale`` elsewhere (poses). Every operation records its wall time, the
solver's residual evaluations (a deterministic measure of its work) and whether it succeeded
(thesis ch. 6, "Computational Operations").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from ftamp.errors import InputError
from ftamp.nlp.factor import Kind, Ref
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.solver import ALConfig, AugmentedLagrangian, NLPStatus
from ftamp.nlp.values import Values
from ftamp.nlp.variable import Variable
from ftamp.sampling.problem import SamplingProblem

__all__ = ["SamplerConfig", "Operation", "ConditionalSampler", "ambient_sample"]


def _default_nlp() -> ALConfig:
    # one attempt per operation (the randomness is the initial guess); inner solves to a 1e-3
    # relative gain as the planners use; a bounded evaluation count keeps a run deterministic
    return ALConfig(restarts=1, inner_rtol=1e-3, time_limit=10.0, max_evaluations=600)


@dataclass(frozen=True)
class SamplerConfig:
    """Settings of the conditional sampling operations."""

    #: the NLP solver's settings (one attempt, inner rtol 1e-3, ≤ 600 evaluations, 10 s cap);
    #: its ``tol`` is also the tolerance every full sample is checked against
    nlp: ALConfig = field(default_factory=_default_nlp)
    #: initial guess of a new variable: ``"ambient"`` (bounds where finite, else
    #: centre ± scale) or ``"center"`` (:meth:`Variable.sample`: centre ± scale clipped)
    init: str = "ambient"

    def __post_init__(self) -> None:
        if self.init not in ("ambient", "center"):
            raise InputError("init must be 'ambient' or 'center'", field="init", value=self.init)
        if self.nlp.restarts < 1:
            raise InputError("the NLP needs at least one attempt", field="nlp.restarts",
                             value=self.nlp.restarts)

    def with_overrides(self, evaluations: int | None = None, init: str | None = None
                       ) -> "SamplerConfig":
        """This config with a problem's own ``sampling_evaluations`` / ``sampling_init``
        (None keeps this config's)."""
        nlp = self.nlp if evaluations is None else replace(self.nlp, max_evaluations=evaluations)
        return replace(self, nlp=nlp, init=init or self.init)


def ambient_sample(v: Variable, rng: np.random.Generator) -> np.ndarray:
    """Uniform within the bounds where they are finite, within ``init_center ± init_scale``
    elsewhere."""
    lo = np.where(np.isfinite(v.lower), v.lower, v.init_center - v.init_scale)
    hi = np.where(np.isfinite(v.upper), v.upper, v.init_center + v.init_scale)
    return rng.uniform(lo, hi)


@dataclass(frozen=True)
class Operation:
    """One executed transition."""

    source: int                  #: assignment state before (mask)
    target: int                  #: assignment state after, if it succeeds (mask)
    success: bool                #: the subproblem was solved to the tolerance
    time_s: float                #: wall-clock seconds of the operation
    evaluations: int             #: residual evaluations of the solver (deterministic work)
    rows: int                    #: residual rows of the subproblem
    status: str                  #: the solver's status ("feasible", "infeasible", …)
    values: Values | None = field(default=None, repr=False)  #: the new variables' values

    @property
    def work(self) -> int:
        """Evaluations × rows: the operation's work, independent of the machine's speed."""
        return self.evaluations * max(self.rows, 1)


class ConditionalSampler:
    """Executes transitions of one :class:`SamplingProblem`."""

    def __init__(self, problem: SamplingProblem, config: SamplerConfig | None = None):
        self.problem = problem
        self.config = config or SamplerConfig()
        cfg = self.config.nlp
        if cfg.compact is False:
            cfg = type(cfg)(**{**cfg.__dict__, "compact": True})
        self._solver = AugmentedLagrangian(cfg)
        self._factors: dict[tuple[int, int], tuple] = {}

    def subproblem_factors(self, source: int, target: int) -> tuple:
        """The constraint factors inside ``target`` that touch a new variable."""
        key = (source, target)
        got = self._factors.get(key)
        if got is None:
            s = self.problem.structure
            new = target & ~source
            got = tuple(f for f, m in zip(self.problem.nlp.factors, s.factor_masks)
                        if not (m & ~target) and (m & new) and f.kind is not Kind.COST)
            self._factors[key] = got
        return got

    def run(self, source: int, target: int, values: Values, rng: np.random.Generator) -> Operation:
        """Assign ``target \\ source`` given ``values`` of every variable in ``source``."""
        s = self.problem.structure
        if source & ~target or source == target:
            raise InputError("a transition must add variables to its source", field="target",
                             value=s.describe(target))
        t0 = time.perf_counter()
        nlp = self.problem.nlp
        new_keys = s.keys_of(target & ~source)
        fixed_keys = s.keys_of(source)
        missing = [k for k in fixed_keys if k not in values]
        if missing:
            raise InputError("the source state's variables need values", field="values", value=missing)
        init = Values()
        for k in new_keys:
            v = nlp.variable(k)
            init[k] = ambient_sample(v, rng) if self.config.init == "ambient" else v.sample(rng)
        factors = self.subproblem_factors(source, target)
        if not factors:
            # nothing constrains the new variables: the random guess is the sample
            vals = Values({k: np.clip(init[k], nlp.variable(k).lower, nlp.variable(k).upper)
                           for k in new_keys})
            return Operation(source, target, True, time.perf_counter() - t0, 0, 0, "feasible", vals)
        used = {k for f in factors for k in f.keys}
        sub = FactoredNLP([nlp.variable(k) for k in nlp.keys if k in used or k in new_keys],
                          list(factors), name=f"o[{s.describe(source)}->{s.describe(target)}]")
        for k in fixed_keys:
            if k in used:
                sub.add_factor(Ref(k, values[k], name=f"fixed({k})"))
                init[k] = values[k]
        seed = int(rng.integers(0, 2**31 - 1))
        res = self._solver.solve(sub, init=init, seed=seed)
        rows = sum(f.dim for f in factors)
        ok = res.status is NLPStatus.FEASIBLE
        vals = Values({k: res.values[k] for k in new_keys}) if ok else None
        return Operation(source, target, ok, time.perf_counter() - t0, int(res.evaluations), rows,
                         res.status.value, vals)
