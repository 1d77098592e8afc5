"""Single-start success of the keyframes NLP of stored plans, under solver-setting variants.

Takes the plan each benchmark record found (``ftamp bench --store``), builds its keyframes NLP
and solves it from ``--starts`` random starts (seeds 0..N-1) for every variant, reporting how
many ended feasible and the time. A variant is ``NAME=JSON`` of ``ALConfig`` overrides (tuples as
lists), e.g.::

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src .venv/bin/python bench/keyframe_starts.py \\
        --store out/bench/soft15_def.jsonl --seed 0 --starts 10 \\
        --variant 'd1={}' --variant 'd10={"damping0": 10.0}'

``--restarts`` sets ``ALConfig.restarts`` (default 1: single starts); ``--problems`` filters.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace

from ftamp.benchmarks import named_problem
from ftamp.nlp.solver import AugmentedLagrangian
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solvers.base import SolverConfig


def _variant(text: str) -> tuple[str, dict]:
    name, sep, spec = text.partition("=")
    if not sep:
        raise SystemExit(f"--variant {text!r}: expected NAME=JSON")
    kw = json.loads(spec)
    return name, {k: tuple(v) if isinstance(v, list) else v for k, v in kw.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True)
    ap.add_argument("--seed", type=int, default=0, help="take the plan of this record seed")
    ap.add_argument("--problems", default="", help="comma-separated; default: all in the store")
    ap.add_argument("--starts", type=int, default=10)
    ap.add_argument("--restarts", type=int, default=1)
    ap.add_argument("--variant", action="append", default=[], help="NAME=JSON (repeatable)")
    args = ap.parse_args()
    variants = dict(_variant(v) for v in args.variant) or {"default": {}}
    wanted = {p for p in args.problems.split(",") if p}
    plans: dict[str, list[str]] = {}
    with open(args.store) as f:
        for line in f:
            r = json.loads(line).get("result") or {}
            if r.get("seed") == args.seed and r.get("plan") and (not wanted or r["problem"] in wanted):
                plans.setdefault(r["problem"], r["plan"])
    base = replace(SolverConfig().nlp, restarts=args.restarts)
    total = {k: [0, 0.0] for k in variants}
    for prob, plan in plans.items():
        nlp = keyframes_nlp(build_graph(domain_from_problem(named_problem(prob)), plan))
        row = []
        for name, kw in variants.items():
            cfg = replace(base, **kw)
            ok, t0 = 0, time.perf_counter()
            for s in range(args.starts):
                ok += AugmentedLagrangian(cfg).solve(nlp, seed=s).feasible
            dt = time.perf_counter() - t0
            total[name][0] += ok
            total[name][1] += dt
            row.append(f"{name} {ok}/{args.starts} {dt:.1f}s")
        print(f"{prob:16s} {len(plan):2d} actions | " + " | ".join(row), flush=True)
    print("total | " + " | ".join(f"{k} {v[0]}/{args.starts * len(plans)} {v[1]:.1f}s"
                                  for k, v in total.items()))


if __name__ == "__main__":
    main()
