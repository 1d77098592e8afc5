"""The thesis' metrics for DGCS samplers on held-back instances (ch. 8, "Ablation Study"), for
any scenario (the test folder's dataset names it).

For every test instance (an item of a dataset generated with another seed than the training
set), each method draws ``n`` seeds; each seed is projected with the existing AL solver
(:func:`~ftamp.learning.dgcs.generators.solve_from`, warm-started at the seed, checked on every
factor of the uncompacted keyframe NLP). Per method:

* **error** -- the seeds' constraint violation ‖φ(x; τ)‖² over every factor of the compacted
  keyframe NLP (collisions included, numpy) and the variable bounds (lower is better);
* **precision** / **coverage** -- the mean distance from each seed (solution) to its nearest
  reference solution of the instance, and from each reference solution to its nearest seed
  (solution); Euclidean in the flat variable vector (metres and radians); lower is better;
* **success** -- the fraction of seeds whose projection is feasible;
* **evaluations** -- the mean residual evaluations of a projection (the solver's effort);
* **trials** -- the seeds projected, in order, until the first feasible solution (an unsolved
  instance counts ``n``, as the thesis counts its unsolved instances as 10 trials).

Methods: *Rand* (the solver's own random start, ``Variable.sample``), *Rand Data* (a solution of
a random training instance) and trained model files (:func:`model_method`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ftamp.learning.dgcs.generators import (flatten, scenario_of, scene_from_vector, solve_from,
                                            unflatten)
from ftamp.nlp.factor import EvalContext, Kind


def _values(sp, x: np.ndarray) -> dict[str, np.ndarray]:
    """A flat solution of ``sp``'s variables (in the order of its keys) as values."""
    return unflatten(x, sp.nlp.keys, [sp.nlp.variable(k).dim for k in sp.nlp.keys])


def constraint_error(sp, x: np.ndarray) -> float:
    """‖[h, max(0, g)]‖² of every factor of the compacted keyframe NLP, plus the squared
    violation of the variables' bounds, at the flat solution ``x``."""
    vals = _values(sp, x)
    total = 0.0
    for f in sp.nlp.factors:
        if f.kind is Kind.COST:
            continue
        r, _ = f.evaluate([vals[k] for k in f.keys], False, EvalContext(False))
        r = np.asarray(r, dtype=float)
        ne = f.dim if f.kind is Kind.EQ else (0 if f.kind is Kind.INEQ else f.n_eq)
        total += float(np.sum(r[:ne] ** 2) + np.sum(np.maximum(r[ne:], 0.0) ** 2))
    for v in sp.nlp.variables:
        z = vals[v.key]
        total += float(np.sum(np.maximum(v.lower - z, 0) ** 2) + np.sum(np.maximum(z - v.upper, 0) ** 2))
    return total


def _nn_mean(a: np.ndarray, b: np.ndarray) -> float:
    """Mean over the rows of ``a`` of the distance to the nearest row of ``b``."""
    if len(a) == 0 or len(b) == 0:
        return float("nan")
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)
    return float(d.min(axis=1).mean())


def rand_method(sp, item, n: int, rng: np.random.Generator) -> np.ndarray:
    """*Rand*: the solver's random starts (``Variable.sample``)."""
    return np.stack([flatten({v.key: v.sample(rng) for v in sp.nlp.variables}, sp.nlp.keys)
                     for _ in range(n)])


def rand_data_method(train_x: np.ndarray):
    """*Rand Data*: solutions of random training instances."""
    def draw(sp, item, n, rng):
        return train_x[rng.integers(0, len(train_x), n)]
    return draw


def model_method(path):
    """Seeds from a trained model file (torch is imported here)."""
    import torch

    from ftamp.learning.dgcs.train import load_net

    net, _ = load_net(path)

    def draw(sp, item, n, rng):
        g = torch.Generator().manual_seed(int(rng.integers(0, 2**31 - 1)))
        tau = torch.tensor(item["tau"][None], dtype=torch.float32)
        return net.sample(tau, n, generator=g)[0].double().numpy()
    return draw


@dataclass(frozen=True)
class MethodScores:
    """One row of the ablation table (means over instances; ± their standard deviation)."""

    method: str
    error: float
    error_sd: float
    seed_precision: float
    seed_coverage: float
    sol_precision: float
    sol_coverage: float
    success: float
    evaluations: float
    trials: float
    #: per instance, the seeds projected until the first feasible one (n + 1: none was)
    trials_per_instance: tuple[int, ...] = ()

    def solved_within(self, k: int) -> float:
        """The share of instances solved within ``k`` trials (the cumulative-solved curve)."""
        t = np.asarray(self.trials_per_instance)
        return float(np.mean(t <= k)) if t.size else float("nan")

    def row(self) -> str:
        return (f"| {self.method} | {self.seed_coverage:.3f} | {self.seed_precision:.3f} | "
                f"{self.error:.3g} ± {self.error_sd:.2g} | {self.sol_coverage:.3f} | "
                f"{self.sol_precision:.3f} | {self.success:.2f} | {self.evaluations:.1f} | "
                f"{self.trials:.2f} |")


TABLE_HEADER = ("| method | seeds: coverage | precision | error | solutions: coverage | "
                "precision | success | evaluations | trials |\n|---|---|---|---|---|---|---|---|---|")


def evaluate(methods: dict, test_data, *, n: int = 10, seed: int = 0, config=None,
             progress=None) -> list[MethodScores]:
    """Score every method (name -> ``draw(sp, item, n, rng)``) on every instance of
    ``test_data`` (module docstring). ``config``: the projection's ALConfig."""
    scenario = scenario_of(test_data.manifest.dataset)
    items = [item for _, item in test_data]
    sps = [scenario.sampling_problem(scene_from_vector(it["scene"])) for it in items]
    out = []
    for name, draw in methods.items():
        rng = np.random.default_rng(seed)
        errs, sp_, sc_, solp, solc, succ, evals, trials = [], [], [], [], [], [], [], []
        for i, (sp, item) in enumerate(zip(sps, items)):
            ref = np.atleast_2d(item["solutions"])
            seeds = np.asarray(draw(sp, item, n, rng), dtype=float)
            errs.append(np.mean([constraint_error(sp, x) for x in seeds]))
            sp_.append(_nn_mean(seeds, ref))
            sc_.append(_nn_mean(ref, seeds))
            sols, n_ok, n_ev, first = [], 0, 0, len(seeds) + 1
            for j, x in enumerate(seeds):
                ok, res = solve_from(sp, _values(sp, x), int(rng.integers(0, 2**31 - 1)), config)
                n_ev += res.evaluations
                if ok:
                    first = min(first, j + 1)
                    n_ok += 1
                    sols.append(flatten(res.values, sp.nlp.keys))
            sols = np.array(sols).reshape(-1, ref.shape[1])
            solp.append(_nn_mean(sols, ref))
            solc.append(_nn_mean(ref, sols))
            succ.append(n_ok / len(seeds))
            evals.append(n_ev / len(seeds))
            trials.append(first)
            if progress is not None:
                progress({"method": name, "instance": i + 1, "of": len(items)})
        out.append(MethodScores(name, float(np.mean(errs)), float(np.std(errs)),
                                float(np.mean(sp_)), float(np.mean(sc_)),
                                float(np.nanmean(solp)), float(np.nanmean(solc)),
                                float(np.mean(succ)), float(np.mean(evals)),
                                float(np.mean(np.minimum(trials, len(seeds)))),
                                tuple(int(t) for t in trials)))
    return out
