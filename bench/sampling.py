"""Sampling many diverse keyframe solutions of one plan (thesis ch. 6): Tree (MCTS), Tree-warm,
Expert 1 (joint), Expert 2 (one by one), Expert 3 (sequential keyframes), Rand and the outside
peer ``optsam`` (rai's ``NLP_Sampler`` on the whole NLP, each point projected by our solver:
:mod:`ftamp.sampling.peers`; ``optsam_raw``: its points unprojected, ``--optsam-option KEY=VALUE``:
its options) — the same graph and budget per problem instance.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/sampling.py --problems sample_handover \\
        --budget 15 --seeds 1

``--problems`` takes built-in problems or files, comma-separated; a family name
(``sample_handover``) stands for its instances ``sample_handover_0`` … ``_7``. The plan is each
problem's fixed ``plan`` (``--plan`` overrides it for every problem). Every instance of one
run must have the same assignment structure (a family: one warm start fits all). The
operations use each problem file's ``sampling_evaluations`` / ``sampling_init`` where it sets
them (``--init`` overrides the latter).

Per method and instance: valid full samples (each checked on every factor of the keyframe
NLP), samples/s *including* the policy's overhead (wall time of the whole run) and over the
second half of the budget (after the policies learned), rollouts, the operations' success
rate, the projected coverage (per variable, the occupied cells of a grid — 0.25 rad joints,
2 cm / 0.25 rad poses — divided by Tree's on the same instance and seed, then averaged over
the variables) and one diversity figure: the mean nearest-neighbour distance among the first
K samples (K the smallest sample count ≥ 2 of the methods on that instance and seed, at most
20), each coordinate in units of its coverage cell.

Tree-warm on an instance starts from the average of Tree's trees on the *other* instances of
the run (the chapter's "average reward from previous problems" of the family), same seed; with
a single instance, from Tree's other seeds (one seed: one extra Tree run, seed 1000).
``--warm-budget S``: those trees come from separate Tree runs of S seconds (seed 100 + seed)
instead of the measured ones — a family's experience is not limited to one budget.
``--warm-start FILE`` uses a saved file instead; ``--save-warm-start FILE`` writes the average
of this run's trees.
"""

from __future__ import annotations

import argparse
import datetime
import math
import platform
import sys
from collections import Counter

import numpy as np

from ftamp import api
from ftamp.benchmarks import builtin_problems
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.nlp.peers import available_peers
from ftamp.sampling import (GenerateConfig, RandomPolicy, SamplerConfig, SamplingProblem, UCTPolicy,
                            WarmStart, cell_sizes, expert_joint, expert_keyframes,
                            expert_one_by_one, generate_solutions, mean_nearest_neighbour,
                            normalised_coverage, projected_coverage)
from ftamp.sampling.peers import generate_with_rai_sampler

METHODS = ("tree", "tree_warm", "expert1", "expert2", "expert3", "rand", "optsam", "optsam_raw")
LABELS = {"tree": "Tree (MCTS)", "tree_warm": "Tree-warm", "expert1": "Expert 1 (joint)",
          "expert2": "Expert 2 (one by one)", "expert3": "Expert 3 (keyframes)", "rand": "Rand",
          "optsam": "optsam (rai NLP_Sampler + projection)",
          "optsam_raw": "optsam, rai's points as they are"}
#: the methods of the outside sampler (left out, with the reason, where robotic is missing)
PEER_METHODS = ("optsam", "optsam_raw")
#: the methods a run makes unless --methods says otherwise
DEFAULT_METHODS = METHODS[:-1]
EXPERTS = ("expert1", "expert2", "expert3")
#: at most this many samples enter the nearest-neighbour figure
NN_MAX = 20


def _key_value(text: str) -> tuple[str, object]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    for kind in (int, float):
        try:
            return key, kind(value)
        except ValueError:
            pass
    return key, value


def expand_problems(spec: str) -> list[str]:
    """``a,b`` → [a, b]; a family name (``sample_handover``) → its built-in instances."""
    out = []
    names = builtin_problems()
    for p in (x.strip() for x in spec.split(",")):
        if not p:
            continue
        fam = sorted((n for n in names if n.startswith(p + "_") and n[len(p) + 1:].isdigit()),
                     key=lambda n: int(n[len(p) + 1:]))
        out.extend(fam if fam and p not in names else [p])
    if not out:
        raise SystemExit("--problems names no problem")
    return out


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


def _sequence(seq) -> str:
    return ", ".join(g[0] if len(g) == 1 else "(" + ",".join(g) + ")" for g in seq)


def _rate_second_half(res, budget: float) -> float:
    late = [x for x in res.samples if x.time_s >= budget / 2]
    span = res.wall_s - budget / 2
    return len(late) / span if span > 0 else 0.0


def run(args) -> str:
    names = expand_problems(args.problems)
    problems: dict[str, SamplingProblem] = {}
    plans: dict[str, str] = {}
    cfgs: dict[str, GenerateConfig] = {}
    for n in names:
        prob = api.load(n)
        cfgs[n] = GenerateConfig(budget_s=args.budget, cost=args.cost,
                                 sampler=SamplerConfig().with_overrides(
                                     prob.settings.sampling_evaluations,
                                     args.init or prob.settings.sampling_init))
        plan = args.plan or (";".join(prob.plan) if prob.plan else None)
        if not plan:
            raise SystemExit(f"{n}: the problem has no fixed plan; pass --plan")
        plans[n] = plan
        problems[n] = SamplingProblem.from_plan(domain_from_problem(prob), plan, name=n)
    first = problems[names[0]]
    s = first.structure
    for n in names[1:]:
        if problems[n].structure.signature() != s.signature():
            raise SystemExit(f"{n} has another assignment structure than {names[0]} "
                             f"({problems[n].structure.signature()} vs {s.signature()}): "
                             f"one run is one family")
    graphs = {n: p.structure.transition_graph() for n, p in problems.items()}
    cells = cell_sizes(first.nlp)
    methods = [m for m in args.methods.split(",") if m]
    for m in methods:
        if m not in METHODS:
            raise SystemExit(f"unknown method {m!r} (known: {', '.join(METHODS)})")
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    order = [m for m in METHODS if m in methods]
    if "tree_warm" in order and "tree" not in order and not (args.warm_start or args.warm_budget):
        order = ["tree"] + order  # the warm start needs the trees
    results: dict[tuple[str, str], list] = {}
    trees: dict[tuple[str, int], WarmStart] = {}
    if args.warm_budget and "tree_warm" in order and not args.warm_start:
        # the trees Tree-warm starts from: their own Tree runs, longer than the measured ones
        for n in names:
            wcfg = GenerateConfig(budget_s=args.warm_budget, cost=args.cost,
                                  sampler=cfgs[n].sampler)
            for seed in seeds:
                p = UCTPolicy(c=args.c)
                r = generate_solutions(problems[n], p, wcfg, seed=100 + seed, graph=graphs[n])
                trees[(n, seed)] = p.export(f"{n}/warm{seed}")
                print(f"# warm-up tree {n} seed {100 + seed}: {len(r.samples)} samples, "
                      f"{r.rollouts} rollouts", file=sys.stderr)

    def policy(m: str, name: str, seed: int):
        if m == "tree":
            return UCTPolicy(c=args.c)
        if m == "tree_warm":
            if args.warm_start:
                ws = WarmStart.load(args.warm_start, s)
            else:
                others = [w for (n, k), w in trees.items() if n != name and k == seed]
                if not others:  # one instance: the other seeds on it
                    others = [w for (n, k), w in trees.items() if n == name and k != seed]
                if not others:
                    p = UCTPolicy(c=args.c)
                    generate_solutions(problems[name], p, cfgs[name], seed=1000,
                                       graph=graphs[name])
                    trees[(name, 1000)] = p.export(f"{name}/seed1000")
                    others = [trees[(name, 1000)]]
                ws = WarmStart.average(others)
            return UCTPolicy(c=args.c, warm_start=ws, m_equiv=args.m_equiv)
        if m == "expert1":
            return expert_joint(s)
        if m == "expert2":
            return expert_one_by_one(graphs[name])
        if m == "expert3":
            return expert_keyframes(problems[name])
        return RandomPolicy()

    why = available_peers()["rai"]
    for m in [m for m in order if m in PEER_METHODS and why]:
        print(f"# {m} left out: {why}", file=sys.stderr)
        order.remove(m)
        methods.remove(m)
    rai_options = dict(args.optsam_option)
    for m in order:
        for n in names:
            for seed in seeds:
                if m in PEER_METHODS:
                    res = generate_with_rai_sampler(problems[n], cfgs[n], seed=seed,
                                                    project=m == "optsam", options=rai_options)
                else:
                    pol = policy(m, n, seed)
                    res = generate_solutions(problems[n], pol, cfgs[n], seed=seed,
                                             graph=graphs[n])
                results.setdefault((m, n), []).append(res)
                if m == "tree" and not args.warm_budget:
                    trees[(n, seed)] = pol.export(f"{n}/seed{seed}")
                print(f"# {m} {n} seed {seed}: {len(res.samples)} samples, {res.rollouts} "
                      f"rollouts, {res.wall_s:.1f} s", file=sys.stderr)
    if args.save_warm_start and trees:
        WarmStart.average([w for (n, k), w in sorted(trees.items()) if k in seeds]
                          ).save(args.save_warm_start)

    # per (method, instance): figures averaged over the seeds
    fig: dict[tuple[str, str], dict] = {}
    for n in names:
        for i, seed in enumerate(seeds):
            runs = {m: results[(m, n)][i] for m in order}
            counts = [len(r.samples) for r in runs.values() if len(r.samples) >= 2]
            k = min(min(counts), NN_MAX) if counts else 0
            ref = (projected_coverage([x.values for x in runs["tree"].samples], cells)
                   if "tree" in runs else None)
            for m, r in runs.items():
                d = fig.setdefault((m, n), {"n": [], "rate": [], "late": [], "roll": [],
                                            "succ": [], "cov": [], "nn": []})
                d["n"].append(len(r.samples))
                d["rate"].append(r.samples_per_s)
                d["late"].append(_rate_second_half(r, args.budget))
                d["roll"].append(r.rollouts)
                d["succ"].extend(o.success for o in r.operations)
                if ref is not None:
                    c = normalised_coverage(projected_coverage([x.values for x in r.samples], cells), ref)
                    vals = [v for v in c.values() if not math.isnan(v)]
                    if vals:
                        d["cov"].append(float(np.mean(vals)))
                if k >= 2 and len(r.samples) >= k:
                    d["nn"].append(mean_nearest_neighbour([x.values for x in r.samples[:k]], cells))

    def mean(xs):
        return float(np.mean(xs)) if len(xs) else float("nan")

    def f2(x):
        return "–" if math.isnan(x) else f"{x:.2f}"

    lines = [
        f"**{', '.join(names) if len(names) <= 2 else names[0] + ' … ' + names[-1]}** — plan "
        f"`{plans[names[0]]}`" + ("" if len(set(plans.values())) == 1 else " (and others)")
        + f": {s.n} variables ({', '.join(f'{v.key} {v.dof}' for v in s.variables)}), "
        f"transitions {s.complete_transitions} complete → {graphs[names[0]].n_transitions} after "
        f"pruning; budget {args.budget:g} s per run, seeds {seeds[0]}–{seeds[-1]}, cost `{args.cost}`, "
        f"init `{cfgs[names[0]].sampler.init}`, ≤ {cfgs[names[0]].sampler.nlp.max_evaluations} "
        f"evaluations per operation.", "",
        "Averaged over the instances (samples/s: min–max over the instances in brackets):", "",
        "| method | samples | samples/s | samples/s, 2nd half | rollouts | op. success | "
        "coverage vs Tree | NN distance |",
        "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for m in order:
        if m not in methods:
            continue
        per = [fig[(m, n)] for n in names]
        rates = [mean(d["rate"]) for d in per]
        succ = [x for d in per for x in d["succ"]]
        lines.append(
            f"| {LABELS[m]} | {mean([x for d in per for x in d['n']]):.1f} | {mean(rates):.2f} "
            f"[{min(rates):.2f}–{max(rates):.2f}] | {mean([mean(d['late']) for d in per]):.2f} | "
            f"{mean([x for d in per for x in d['roll']]):.0f} | "
            f"{100 * mean(succ) if succ else float('nan'):.0f} % | "
            f"{f2(mean([x for d in per for x in d['cov']]))} | "
            f"{f2(mean([x for d in per for x in d['nn']]))} |")
    if len(names) > 1:
        shown = [m for m in order if m in methods]
        lines += ["", "Samples/s per instance (whole run, overhead included):", "",
                  "| instance | " + " | ".join(LABELS[m] for m in shown)
                  + (" | Tree-warm / best Expert |" if "tree_warm" in shown else " |"),
                  "|---|" + "---:|" * (len(shown) + ("tree_warm" in shown))]
        for n in names:
            row = [mean(fig[(m, n)]["rate"]) for m in shown]
            extra = ""
            if "tree_warm" in shown:
                best = max((mean(fig[(m, n)]["rate"]) for m in EXPERTS if m in shown), default=0.0)
                tw = mean(fig[("tree_warm", n)]["rate"])
                extra = f" {tw / best:.2f} |" if best > 0 else " – |"
            lines.append(f"| {n} | " + " | ".join(f"{x:.2f}" for x in row) + " |" + extra)
    if "tree" in order:
        lines += ["", "Tree's most frequent successful sequence per instance (all seeds):", "",
                  "| instance | sequence | samples |", "|---|---|---:|"]
        for n in names:
            cnt = Counter(tuple(x.sequence) for r in results[("tree", n)] for x in r.samples)
            if cnt:
                seq, c = cnt.most_common(1)[0]
                lines.append(f"| {n} | `{_sequence(seq)}` | {c} |")
            else:
                lines.append(f"| {n} | (no sample) | 0 |")
        lines += ["", f"Tree's most frequent operations on {names[0]} (all seeds):", "",
                  "| transition | kind | count | mean ms | success |", "|---|---|---:|---:|---:|"]
        acc: dict[tuple[int, int], list] = {}
        for r in results[("tree", names[0])]:
            for o in r.operations:
                acc.setdefault((o.source, o.target), []).append(o)
        for (w, t), ops in sorted(acc.items(), key=lambda kv: -len(kv[1]))[:args.top]:
            lines.append(f"| `{s.describe(w)} → {s.describe(t & ~w)}` | "
                         f"{_kind_label(first, w, t)} | {len(ops)} | "
                         f"{1e3 * np.mean([o.time_s for o in ops]):.1f} | "
                         f"{100 * np.mean([o.success for o in ops]):.0f} % |")
    lines += ["", f"{datetime.date.today().isoformat()}, {platform.machine()}, "
              f"Python {platform.python_version()}"]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--problems", "--problem", default="sample_handover",
                    help="built-in problems or files, comma-separated; a family name stands for "
                         "its instances (default sample_handover)")
    ap.add_argument("--plan", default=None,
                    help="the plan, actions separated by ';' (default: each problem's fixed plan)")
    ap.add_argument("--budget", type=float, default=15.0, help="seconds per run (default 15)")
    ap.add_argument("--seeds", type=int, default=1, help="seeds per method and instance (default 1)")
    ap.add_argument("--first-seed", type=int, default=0, help="seeds start here (default 0)")
    ap.add_argument("--methods", default=",".join(DEFAULT_METHODS),
                    help="comma-separated: " + ", ".join(METHODS) + " (default all but optsam_raw)")
    ap.add_argument("--optsam-option", action="append", default=[], type=_key_value,
                    metavar="KEY=VALUE", help="an NLP_Sampler.setOptions keyword of the optsam "
                    "methods (repeatable; numbers are read as numbers)")
    ap.add_argument("--cost", choices=("work", "time"), default="work",
                    help="operation cost the rewards use (default work: deterministic)")
    ap.add_argument("--init", choices=("ambient", "center"), default=None,
                    help="initial guess of the new variables (default: the problem's "
                         "sampling_init, else ambient)")
    ap.add_argument("--c", type=float, default=1.0, help="UCT exploration constant (default 1)")
    ap.add_argument("--m-equiv", type=float, default=5.0, help="warm start's visit count (default 5)")
    ap.add_argument("--warm-budget", type=float, default=None,
                    help="Tree-warm from trees of their own Tree runs of this many seconds (seed "
                         "100 + seed) on the other instances, instead of the measured Tree runs")
    ap.add_argument("--warm-start", help="Tree-warm from this file instead of the other instances")
    ap.add_argument("--save-warm-start", help="write the average of this run's trees here")
    ap.add_argument("--top", type=int, default=8, help="operations listed (default 8)")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.first_seed < 0 or args.budget <= 0 or (args.warm_budget is not None and args.warm_budget <= 0):
        raise SystemExit("--seeds must be ≥ 1, --first-seed ≥ 0, --budget and --warm-budget positive")
    print(run(args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
