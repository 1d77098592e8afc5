"""An outside sampler on the same factored NLP: rai's ``NLP_Sampler`` (what PyPI's ``optsam``
re-exports), run under :func:`generate_solutions`' budget and checks.

:func:`generate_with_rai_sampler` calls ``NLP_Sampler.sample()`` on the whole compacted keyframe
NLP (:mod:`ftamp.nlp.peers.rai_sampler`) until the budget or ``max_samples`` is reached. rai
accepts a point at an error of 0.01 summed over features; our check asks for every factor
within the solver tolerance (1e-4). So each returned point is, by default, *projected*: our
Augmented-Lagrangian solver (the sampling operations' settings, feasibility mode) starts from
it — the role the chapter's projection plays for a learned sampler. ``project=False`` keeps rai's
points as they are (they then rarely pass). Every kept sample passed
:meth:`SamplingProblem.check`, the same check the MCTS samples pass; the run's time includes
rai's calls and the projections.
"""

from __future__ import annotations

import time

import numpy as np

from ftamp.errors import InputError
from ftamp.nlp.factor import Kind
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.solver import AugmentedLagrangian, NLPStatus
from ftamp.nlp.values import Values
from ftamp.sampling.mcts import GenerateConfig, Progress, Sample, SamplingResult
from ftamp.sampling.problem import SamplingProblem
from ftamp.sampling.transitions import Operation

__all__ = ["generate_with_rai_sampler", "RAI_SAMPLER_METHOD"]

#: the method name a :class:`SamplingResult` of this sampler carries
RAI_SAMPLER_METHOD = "rai NLP_Sampler"


def generate_with_rai_sampler(problem: SamplingProblem, config: GenerateConfig | None = None,
                              seed: int = 0, *, project: bool = True,
                              options: dict | None = None,
                              progress: Progress | None = None) -> SamplingResult:
    """Valid full samples of ``problem`` from rai's ``NLP_Sampler`` within ``config``'s budget.
    ``options``: extra ``NLP_Sampler.setOptions`` keywords. Raises
    :class:`~ftamp.nlp.peers.PeerUnavailable` without ``robotic``. Each call of the sampler is
    one :class:`Operation` (``∅ → all``; evaluations = rai's plus the projection's)."""
    from ftamp.nlp.peers import rai_nlp_sampler

    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError("the seed must be a non-negative integer", field="seed", value=seed)
    cfg = config or GenerateConfig()
    nlp = problem.nlp
    s = problem.structure
    feas = FactoredNLP(list(nlp.variables), [f for f in nlp.factors if f.kind is not Kind.COST],
                       name=f"{problem.name} (constraints)")
    t0 = time.perf_counter()
    sampler = rai_nlp_sampler(feas, seed=int(seed), options=options)
    solver = AugmentedLagrangian(cfg.sampler.nlp)
    rng = np.random.default_rng([int(seed), 3])
    tol = cfg.sampler.nlp.tol
    rows = sum(f.dim for f in feas.factors)
    deadline = t0 + cfg.budget_s
    samples: list[Sample] = []
    ops: list[Operation] = []
    calls = rejected = 0
    compute = 0.0
    everything = (tuple(s.keys_of(s.full)),)
    while time.perf_counter() < deadline:
        if cfg.max_rollouts is not None and calls >= cfg.max_rollouts:
            break
        if cfg.max_samples is not None and len(samples) >= cfg.max_samples:
            break
        t_op = time.perf_counter()
        got = sampler.sample()
        values: Values | None = got.values
        evals, status = got.evaluations, "feasible" if got.max_violation <= tol else "infeasible"
        if project and got.max_violation > tol:
            res = solver.solve(feas, init=got.values, seed=int(rng.integers(0, 2**31 - 1)))
            evals += int(res.evaluations)
            status = res.status.value
            values = res.values if res.status is NLPStatus.FEASIBLE else None
        ok = values is not None and status == "feasible"
        dt = time.perf_counter() - t_op
        compute += dt
        calls += 1
        if ok:
            chk = problem.check(values, tol)
            if chk.ok:
                samples.append(Sample(values.copy(), problem.compacted.expand(values), everything,
                                      chk.max_violation, time.perf_counter() - t0))
            else:
                rejected += 1
                ok = False
        ops.append(Operation(0, s.full, ok, dt, evals, rows, status,
                             values.copy() if ok else None))
        if progress is not None:
            progress({"method": RAI_SAMPLER_METHOD, "rollouts": calls, "samples": len(samples),
                      "elapsed_s": time.perf_counter() - t0})
    return SamplingResult(RAI_SAMPLER_METHOD, samples, ops, calls, time.perf_counter() - t0,
                          rejected, compute)
