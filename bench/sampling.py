"""Sampling many diverse keyframe solutions of one plan (thesis ch. 6): Tree (MCTS), Tree-warm,
Expert 1 (joint), Expert 2 (one by one), Rand on the same graph and budget.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/sampling.py --problem pick_place \\
        --plan "pick B Q B_init;place B Q red_table" --budget 20 --seeds 2

Per method, averaged over the seeds: valid full samples, samples/s *including* the policy's
overhead (wall time of the whole run), rollouts, the operations' success rate, the share of
wall time outside the operations (overhead), and the projected coverage (per variable, the
occupied cells of a grid — 0.25 rad joints, 2 cm / 0.25 rad poses — divided by Tree's on the
same seed, then averaged over the variables). Then, for Tree, the most frequent operations with
their mean time and success rate (the chapter's "Computational Operations").

Tree-warm starts from the average of the *other seeds'* Tree runs on the same problem (with one
seed: of one extra Tree run, seed 1000) — the chapter warm-starts from other instances of a
problem family, which this repository has no second instance of yet. ``--warm-start FILE``
uses a saved file instead; ``--save-warm-start FILE`` writes the average of this run's trees.
"""

from __future__ import annotations

import argparse
import datetime
import math
import platform
import sys

import numpy as np

from ftamp import api
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.sampling import (GenerateConfig, RandomPolicy, SamplerConfig, SamplingProblem, UCTPolicy,
                            WarmStart, cell_sizes, expert_joint, expert_one_by_one,
                            generate_solutions, normalised_coverage, projected_coverage)

METHODS = ("tree", "tree_warm", "expert1", "expert2", "rand")
LABELS = {"tree": "Tree (MCTS)", "tree_warm": "Tree-warm", "expert1": "Expert 1 (joint)",
          "expert2": "Expert 2 (one by one)", "rand": "Rand"}


def _kind_label(problem: SamplingProblem, source: int, target: int) -> str:
    s = problem.structure
    new = [s.variables[s.index[k]] for k in s.keys_of(target & ~source)]
    nq = sum(v.kind == "robot_conf" for v in new)
    npose = len(new) - nq
    if len(new) == s.n:
        return "all jointly"
    parts = []
    if npose:
        parts.append(f"{npose} pose{'s' if npose > 1 else ''}")
    if nq:
        parts.append(f"{nq} conf{'s' if nq > 1 else ''}")
    return " + ".join(parts) + (" (given some)" if source else " (from nothing)")


def run(args) -> str:
    problem = SamplingProblem.from_plan(domain_from_problem(api.load(args.problem)), args.plan,
                                        name=args.problem)
    s = problem.structure
    graph = s.transition_graph()
    cfg = GenerateConfig(budget_s=args.budget, cost=args.cost,
                         sampler=SamplerConfig(init=args.init))
    cells = cell_sizes(problem.nlp)
    methods = [m for m in args.methods.split(",") if m]
    for m in methods:
        if m not in METHODS:
            raise SystemExit(f"unknown method {m!r} (known: {', '.join(METHODS)})")
    seeds = list(range(args.seeds))
    results: dict[str, list] = {m: [] for m in methods}
    trees: dict[int, WarmStart] = {}

    def policy(m: str, seed: int):
        if m == "tree":
            return UCTPolicy(c=args.c)
        if m == "tree_warm":
            if args.warm_start:
                ws = WarmStart.load(args.warm_start, s)
            else:
                others = [w for k, w in trees.items() if k != seed]
                if not others:
                    p = UCTPolicy(c=args.c)
                    generate_solutions(problem, p, cfg, seed=1000, graph=graph)
                    trees[1000] = p.export(f"{args.problem}/seed1000")
                    others = [trees[1000]]
                ws = WarmStart.average(others)
            return UCTPolicy(c=args.c, warm_start=ws, m_equiv=args.m_equiv)
        if m == "expert1":
            return expert_joint(s)
        if m == "expert2":
            return expert_one_by_one(graph)
        return RandomPolicy()

    order = ["tree"] + [m for m in methods if m != "tree"] if "tree" in methods else methods
    if "tree_warm" in methods and "tree" not in methods and not args.warm_start:
        order = ["tree"] + order  # the warm start needs the trees
        results["tree"] = []
    for m in order:
        for seed in seeds:
            pol = policy(m, seed)
            res = generate_solutions(problem, pol, cfg, seed=seed, graph=graph)
            results.setdefault(m, []).append(res)
            if m == "tree":
                trees[seed] = pol.export(f"{args.problem}/seed{seed}")
            print(f"# {m} seed {seed}: {len(res.samples)} samples, {res.rollouts} rollouts, "
                  f"{res.wall_s:.1f} s", file=sys.stderr)
    if args.save_warm_start and trees:
        WarmStart.average([w for k, w in sorted(trees.items()) if k in seeds]).save(args.save_warm_start)

    cover = {m: [projected_coverage([x.values for x in r.samples], cells) for r in rs]
             for m, rs in results.items()}
    lines = [
        f"**{args.problem}** — plan `{args.plan}`: {s.n} variables "
        f"({', '.join(f'{v.key} {v.dof}' for v in s.variables)}), transitions "
        f"{s.complete_transitions} complete → {graph.n_transitions} after pruning; budget "
        f"{args.budget:g} s per run, seeds {args.seeds}, cost `{args.cost}`, init `{args.init}`.",
        "",
        "| method | samples | samples/s | rollouts | op. success | overhead | coverage vs Tree |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for m in order:
        if m not in methods:
            continue
        rs = results[m]
        n = np.mean([len(r.samples) for r in rs])
        rate = np.mean([r.samples_per_s for r in rs])
        roll = np.mean([r.rollouts for r in rs])
        ops = [o for r in rs for o in r.operations]
        succ = 100 * np.mean([o.success for o in ops]) if ops else float("nan")
        over = 100 * np.mean([1 - r.compute_s / r.wall_s for r in rs])
        covs = []
        if "tree" in cover:
            for c, ref in zip(cover[m], cover["tree"]):
                vals = [v for v in normalised_coverage(c, ref).values() if not math.isnan(v)]
                if vals:
                    covs.append(float(np.mean(vals)))
        cov = f"{np.mean(covs):.2f}" if covs else "–"
        lines.append(f"| {LABELS[m]} | {n:.1f} | {rate:.2f} | {roll:.0f} | {succ:.0f} % | "
                     f"{over:.1f} % | {cov} |")
    if "tree" in results:
        lines += ["", "Tree's most frequent operations (all seeds):", "",
                  "| transition | kind | count | mean ms | success |", "|---|---|---:|---:|---:|"]
        acc: dict[tuple[int, int], list] = {}
        for r in results["tree"]:
            for o in r.operations:
                acc.setdefault((o.source, o.target), []).append(o)
        for (w, t), ops in sorted(acc.items(), key=lambda kv: -len(kv[1]))[:args.top]:
            lines.append(f"| `{s.describe(w)} → {s.describe(t & ~w)}` | {_kind_label(problem, w, t)} | "
                         f"{len(ops)} | {1e3 * np.mean([o.time_s for o in ops]):.1f} | "
                         f"{100 * np.mean([o.success for o in ops]):.0f} % |")
    lines += ["", f"{datetime.date.today().isoformat()}, {platform.machine()}, "
              f"Python {platform.python_version()}"]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problem", default="pick_place", help="a built-in problem or a problem file")
    ap.add_argument("--plan", default="pick B Q B_init;place B Q red_table",
                    help="the plan, actions separated by ';'")
    ap.add_argument("--budget", type=float, default=20.0, help="seconds per run (default 20)")
    ap.add_argument("--seeds", type=int, default=2, help="seeds per method (default 2)")
    ap.add_argument("--methods", default=",".join(METHODS), help="comma-separated: " + ", ".join(METHODS))
    ap.add_argument("--cost", choices=("work", "time"), default="work",
                    help="operation cost the rewards use (default work: deterministic)")
    ap.add_argument("--init", choices=("ambient", "center"), default="ambient",
                    help="initial guess of the new variables (default ambient)")
    ap.add_argument("--c", type=float, default=1.0, help="UCT exploration constant (default 1)")
    ap.add_argument("--m-equiv", type=float, default=5.0, help="warm start's visit count (default 5)")
    ap.add_argument("--warm-start", help="Tree-warm from this file instead of the other seeds")
    ap.add_argument("--save-warm-start", help="write the average of this run's trees here")
    ap.add_argument("--top", type=int, default=8, help="operations listed (default 8)")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.budget <= 0:
        raise SystemExit("--seeds must be ≥ 1 and --budget positive")
    print(run(args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
