"""The Factored-NLP Planner with and without the learned conflict proposals, side by side on
the same problems in one process (thesis ch. 9, "Integration in a Conflict-Based TAMP Planner").

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/conflicts_planner.py lab_1 lab_2 ... \\
        [--model default|PATH] [--seeds 0,1] [--time-limit 120] [--trajectory]
    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/conflicts_planner.py --set actions --count 10 \\
        [--first-seed 10000] [--write DIR] [--store FILE.jsonl]

Problems: names or files, or ``--set blocks|robots|actions|train``: the first ``--count``
planning problems of that conflict dataset's generator
(:func:`ftamp.learning.conflicts.problems.planning_problem` with the dataset's parameters:
+Blocks 5 blocks, +Robots 3 Pandas, +Actions goals reached by 8-10 actions) from seed
``--first-seed`` on (default 10000: scenes none of the datasets' items has); ``--write`` saves
them as problem files (``ftamp solve FILE`` replays one).

Per problem and seed: status, time, the time and the NLP solves inside the conflict extraction
(the thesis' measure), all NLP solves, conflicts, of ``fnpp_trng`` (the expert extraction) and
of ``fnpp_trng`` with ``gnn_model`` (GNN+e; ``fnpp_trng_gnn`` for ``default``); then the sums
over the runs both solve and their ratio, and the expert's plan found checked alone (one
given-plan extraction): the part of the extraction's work spent on a plan that turns out
feasible, which no conflict predictor can save. Keyframes only unless ``--trajectory`` (the learned
part only changes the conflict extraction). The model is loaded (and torch imported) once,
before the first timed run. ``--store``: one JSON line per run; a run already in it is not run
again (an interrupted benchmark resumes).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ftamp import api
from ftamp.scene.writer import dump_problem
from ftamp.solvers.fnpp import _proposer

SETS = ("train", "blocks", "robots", "actions")
FIELDS = ("time_s", "extraction_time", "extraction_nlp_calls", "nlp_calls")


def set_problems(name: str, count: int, first_seed: int) -> list:
    """The first ``count`` planning problems of the conflict dataset ``gnn_<name>``."""
    from ftamp.learning.conflicts.data import dataset_spec
    from ftamp.learning.conflicts.problems import planning_problem

    spec = dataset_spec(f"gnn_{name}")
    out, seed = [], first_seed
    while len(out) < count:
        prob = planning_problem(seed, spec)
        if prob is not None:
            out.append(prob)
        seed += 1
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("problems", nargs="*")
    ap.add_argument("--set", choices=SETS, default=None)
    ap.add_argument("--count", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=10000)
    ap.add_argument("--write", type=Path, default=None)
    ap.add_argument("--store", type=Path, default=None)
    ap.add_argument("--model", default="default")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--trajectory", action="store_true")
    args = ap.parse_args()
    if bool(args.problems) == bool(args.set):
        print("conflicts_planner: give problem names or --set, not both or neither",
              file=sys.stderr)
        return 2
    problems = list(args.problems) if args.problems else \
        set_problems(args.set, args.count, args.first_seed)
    if args.write is not None and args.set:
        args.write.mkdir(parents=True, exist_ok=True)
        for prob in problems:
            dump_problem(prob, args.write / f"{prob.name}.json")
    _proposer(args.model)                      # torch and the model, outside the timings
    variants = {"expert": {}, "gnn": {"gnn_model": args.model}}
    done: dict[str, dict] = {}
    if args.store is not None and args.store.is_file():
        for line in args.store.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[r["key"]] = r
    tag = f"time_limit={args.time_limit:g}/trajectory={int(args.trajectory)}/model={args.model}"
    rows = []
    print(f"{'problem':20s} {'seed':>4s} | " + " | ".join(
        f"{v:>6s}: status     s  extr s extr NLPs  NLPs confl  N" for v in variants))
    for prob in problems:
        name = prob if isinstance(prob, str) else prob.name
        for seed in (int(s) for s in args.seeds.split(",")):
            row, cells = {}, []
            for v, opts in variants.items():
                key = f"{name}/{v}/{tag}/seed={seed}"
                if key not in done:
                    sol = api.solve(prob, solver="fnpp_trng", seed=seed,
                                    time_limit=args.time_limit, trajectory=args.trajectory,
                                    options=opts)
                    st = sol.stats
                    done[key] = {"key": key, "problem": name, "variant": v, "seed": seed,
                                 "status": sol.status.value, "solved": bool(sol.solved),
                                 "plan_length": sol.plan_length, "conflicts": len(sol.conflicts),
                                 "time_s": sol.time_s,
                                 **{f: st.get(f, 0) for f in FIELDS[1:]},
                                 "proposals": st.get("proposals", 0),
                                 "proposals_feasible": st.get("proposals_feasible", 0)}
                    if v == "expert" and sol.solved:
                        # the plan found, checked alone: the extraction's work on a plan
                        # that is feasible, which no conflict predictor can save
                        alone = api.solve(prob, plan=sol.plan, seed=seed,
                                          time_limit=args.time_limit, trajectory=args.trajectory)
                        done[key].update(
                            final_check_nlps=alone.stats.get("extraction_nlp_calls", 0),
                            final_check_s=alone.stats.get("extraction_time", 0.0))
                    if args.store is not None:
                        args.store.parent.mkdir(parents=True, exist_ok=True)
                        with args.store.open("a") as f:
                            f.write(json.dumps(done[key]) + "\n")
                r = row[v] = done[key]
                cells.append(f"{'':6s}  {r['status']:7s} {r['time_s']:6.1f} "
                             f"{r['extraction_time']:7.1f} {r['extraction_nlp_calls']:9d} "
                             f"{r['nlp_calls']:5d} {r['conflicts']:5d} {r['plan_length'] or 0:2d}")
            rows.append(row)
            print(f"{name:20s} {seed:4d} | " + " | ".join(cells), flush=True)
    both = [r for r in rows if all(r[v]["solved"] for v in variants)]
    print(f"\nsolved: " + ", ".join(f"{v} {sum(r[v]['solved'] for r in rows)}/{len(rows)}"
                                   for v in variants) + f"; both {len(both)}")
    sums = {v: {f: sum(r[v][f] for r in both) for f in FIELDS} for v in variants}
    for v in variants:
        print(f"{v:7s} over the runs both solve: " + ", ".join(
            f"{f} {sums[v][f]:.1f}" for f in FIELDS))
    if both:
        print("expert / gnn: " + ", ".join(
            f"{f} x{sums['expert'][f] / max(sums['gnn'][f], 1e-9):.2f}" for f in FIELDS))
        fin_n = sum(r["expert"].get("final_check_nlps", 0) for r in both)
        fin_s = sum(r["expert"].get("final_check_s", 0.0) for r in both)
        e = sums["expert"]
        print(f"the found plans checked alone (expert): {fin_n} NLPs "
              f"({fin_n / max(e['extraction_nlp_calls'], 1):.0%} of the extraction's), "
              f"{fin_s:.1f} s ({fin_s / max(e['extraction_time'], 1e-9):.0%})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
