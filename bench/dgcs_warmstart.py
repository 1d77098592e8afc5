"""A DGCS model as the solvers' warm start (``--option warm_start=MODEL``) on held-back
instances: single-start success of the keyframe NLP, trials to the first feasible start, and
the given-plan solve end to end, with and without the model.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/dgcs_warmstart.py --test DIR \\
        --models DIR [--only a,b] [--instances K] [--n 5] [--trials 10] [--table FILE]

``--test``: a dataset folder of ``dgcs_pick_place`` or ``dgcs_handover`` (``ftamp dataset``,
another seed than the training set); ``--models``: a folder of model files of that scenario
(``ftamp train``; every ``*.npz`` of the scenario, or those named by ``--only``);
``--instances K``: the first K test instances. Per instance, its problem is
built from the item's scene (what ``ftamp solve`` would load from the scenario's problem file)
and, per method and seed 0..n-1:

* *single start*: :meth:`ftamp.solvers.context.RunContext.solve_nlp` of the plan's keyframe
  NLP with one attempt — from the solver's random start (*Rand*) or from the model's first
  guess — feasible or not, residual evaluations, wall time (the model's sampling included);
* *trials*: the same with up to ``--trials`` attempts: attempts until the first feasible one
  (an unsolved NLP counts ``--trials``);
* *solve*: ``api.solve(problem, plan=…, trajectory=False, seed=…)`` with the run's defaults
  (the extraction, 3 restarts): solved and validated, its time and evaluations.

Dgcs_assembly's graph (its T joint, its unanchored start) is not one a planner builds from a
problem file, so no planner NLP matches an Assembly model.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--test", type=Path, required=True)
    ap.add_argument("--models", type=Path, required=True)
    ap.add_argument("--only", default="", help="comma-separated model file stems")
    ap.add_argument("--instances", type=int, default=0, help="the first K (default: all)")
    ap.add_argument("--n", type=int, default=5, help="seeds per instance and method")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--table", type=Path, default=None)
    args = ap.parse_args(argv)

    import numpy as np
    import torch

    torch.set_num_threads(1)
    from ftamp import api
    from ftamp.learning.datasets import open_dataset
    from ftamp.learning.dgcs import scenes
    from ftamp.learning.dgcs.generators import scenario_of, scene_from_vector
    from ftamp.learning.dgcs.warmstart import DGCSWarmStart
    from ftamp.learning.modelfile import read_manifest
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.relax import keyframes_nlp
    from ftamp.scene import problem_from_dict
    from ftamp.solvers import SolverConfig
    from ftamp.solvers.context import RunContext
    from ftamp.solvers.options import PlanningOptions

    test = open_dataset(args.test)
    scenario = scenario_of(test.manifest.dataset)
    make = {"dgcs_pick_place": scenes.pick_place_problem_dict,
            "dgcs_handover": scenes.handover_problem_dict}.get(scenario.name)
    if make is None:
        raise SystemExit(f"{scenario.name}: no planner graph matches its models (see --help)")
    only = {m for m in args.only.split(",") if m}
    models = {p.stem: p for p in sorted(args.models.glob("*.npz"))
              if read_manifest(p).get("signature") == scenario.signature
              and (not only or p.stem in only)}
    if not models:
        raise SystemExit(f"{args.models}: no model file of {scenario.name}")
    warm = {name: DGCSWarmStart.from_file(p) for name, p in models.items()}
    methods = ["Rand"] + list(warm)
    acc = {m: {"ss": [], "ev": [], "t": [], "trials": [], "solved": [], "valid": [],
               "solve_t": [], "solve_ev": [], "matched": 0} for m in methods}
    items = list(test)[:args.instances or None]
    t_all = time.perf_counter()
    for ii, (_, item) in enumerate(items):
        prob = problem_from_dict(make(scene_from_vector(item["scene"])), source="<test item>")
        dom = api._domain(prob)
        kf = keyframes_nlp(build_graph(dom, list(prob.plan)))
        for m in methods:
            bound = None if m == "Rand" else warm[m].bind(dom)
            a = acc[m]
            for seed in range(args.n):
                for restarts, key in ((1, "ss"), (args.trials, "trials")):
                    ctx = RunContext(SolverConfig(restarts=restarts, time_limit=60.0),
                                     PlanningOptions(), solver="bench")
                    ctx.warm_start = bound
                    t = time.perf_counter()
                    res = ctx.solve_nlp(kf, seed=seed)
                    dt = time.perf_counter() - t
                    if key == "ss":
                        a["ss"].append(res.feasible)
                        a["ev"].append(res.evaluations)
                        a["t"].append(dt)
                        a["matched"] += ctx.warm_stats.matched
                    else:
                        a["trials"].append(res.attempts if res.feasible else args.trials)
                opts = {} if m == "Rand" else {"warm_start": str(models[m])}
                sol = api.solve(prob, plan=list(prob.plan), trajectory=False, seed=seed,
                                options=opts)
                a["solved"].append(sol.solved)
                a["valid"].append(bool(sol.solved and api.validate(prob, sol).ok))
                a["solve_t"].append(sol.time_s)
                a["solve_ev"].append(sol.stats["nlp_evaluations"])
        sys.stderr.write(f"\r{ii + 1}/{len(items)} instances   ")
    sys.stderr.write("\n")
    mean = lambda v: float(np.mean(v)) if v else float("nan")   # noqa: E731
    lines = [f"{len(items)} held-back {scenario.name} instances x {args.n} seeds "
             f"(`{args.test}`), {datetime.date.today()}, {platform.machine()}: "
             f"{time.perf_counter() - t_all:.0f} s", "",
             "| method | keyframe NLP matched | single-start success | evaluations | time [ms] "
             f"| trials (≤ {args.trials}) | solve: solved | validated | time [s] | evaluations |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for m in methods:
        a = acc[m]
        n_ss = len(a["ss"])
        lines.append(f"| {m} | {a['matched']}/{n_ss} | {mean(a['ss']):.2f} | {mean(a['ev']):.1f} "
                     f"| {1e3 * mean(a['t']):.0f} | {mean(a['trials']):.2f} "
                     f"| {sum(a['solved'])}/{len(a['solved'])} | {sum(a['valid'])}/{len(a['valid'])} "
                     f"| {mean(a['solve_t']):.2f} | {mean(a['solve_ev']):.0f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.table:
        args.table.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
