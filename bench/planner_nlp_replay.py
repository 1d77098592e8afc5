"""Record every NLP the Factored-NLP Planner solves on some problems, then solve the same NLPs
again under other solver settings and report time, evaluations and outcome changes.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/planner_nlp_replay.py \
        --problems lab_5,work_2,field_3,lab_3 --time-limit 12 \
        --variant rtol3 inner_rtol=1e-3 --variant slow_infeasible feasibility_patience=0

"base" replays each NLP with the config it was recorded with; a variant overrides fields of
that config. "flips" counts NLPs whose status differs from the recorded one.
"""

import argparse
import collections
import time
from dataclasses import replace

from ftamp.api import solve
from ftamp.nlp import solver as S


def _parse(items):
    out = {}
    for it in items:
        k, v = it.split("=", 1)
        try:
            out[k] = int(v)
        except ValueError:
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v          # e.g. damping_update=gain_ratio
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problems", default="lab_5,work_2,field_3,lab_3")
    ap.add_argument("--time-limit", type=float, default=12.0)
    ap.add_argument("--variant", nargs="+", action="append", default=[],
                    metavar=("NAME", "FIELD=VALUE"))
    a = ap.parse_args()
    rec = []
    orig = S.AugmentedLagrangian.solve

    def recording(self, nlp, init=None, seed=0, x_ref=None):
        r = orig(self, nlp, init, seed, x_ref)
        rec.append((self.config, nlp, init, seed, x_ref, r.status.value))
        return r

    S.AugmentedLagrangian.solve = recording
    try:
        for p in a.problems.split(","):
            solve(p, solver="fnpp_trng", seed=0, time_limit=a.time_limit, trajectory=False)
    finally:
        S.AugmentedLagrangian.solve = orig
    print(len(rec), "NLPs recorded", dict(collections.Counter(r[5] for r in rec)))
    variants = {"base": {}, **{v[0]: _parse(v[1:]) for v in a.variant}}
    for name, ov in variants.items():
        t0, flips, evals = time.perf_counter(), collections.Counter(), 0
        for cfg, nlp, init, seed, x_ref, status in rec:
            r = S.AugmentedLagrangian(replace(cfg, **ov)).solve(nlp, init, seed, x_ref)
            evals += r.evaluations
            if r.status.value != status:
                flips[(status, r.status.value)] += 1
        print(f"{name:16s} {time.perf_counter() - t0:7.2f} s  evaluations {evals}  flips {dict(flips)}")


if __name__ == "__main__":
    main()
