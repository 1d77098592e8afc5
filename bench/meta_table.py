"""The meta-solver's table (thesis ch. 7, Table "meta solver results"): the 7 problems ×
{meta_opt, meta_sampling, meta, fnpp_trng} × seeds, keyframes only, beside the thesis' numbers
(``--solvers`` may add ``meta_conflicts``, column MetaC, normalised like FNPP).

Runs through the benchmark harness (``ftamp.benchmarks.harness.run_benchmark``: one process per
run, each solution validated, a resumable JSON-lines store), then reads its records:

* compute = time in numeric expansions, as in the thesis ("we consider only the compute time
  spent in the Numeric_Expansion operations"): the record's ``nlp_time`` (seconds in NLP
  solves; a numeric expansion of the meta policies is one NLP, and FNPP's measure is the time
  of all its NLPs, conflict extraction included);
* the number of numeric expansions (``nlp_count``: one NLP per numeric expansion for the meta
  policies, FNPP's NLP count) and the wall time of the run (``time_s``) beside it.

A run that is not solved (and validated) within the time limit counts as infinitely expensive
(it sorts last; a quartile that falls on it is ``inf``). Q1 / median / Q3 are normalised, per
problem, by the best median of the thesis' three policies (Opt, Sampling, Meta), as in the
thesis; FNPP is normalised by the same number. Marks as in the thesis' colours: ``**x**`` the
best of the three policies in that column, ``x!`` worse than 1.5 × that best. Summary: the mean
over the problems of each column (the thesis' summary row).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/meta_table.py --seeds 20 \\
        --store out/bench/meta_table.jsonl --table out/bench/meta_table.md

Bad input (seeds < 1, a time limit that is not positive, an unknown problem or solver) is exit 2
before anything runs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ftamp.benchmarks.meta_table import LABEL, PROBLEMS, SOLVERS, format_meta_table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1 (default 20)")
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds per run (default 60)")
    ap.add_argument("--problems", default=",".join(PROBLEMS))
    ap.add_argument("--solvers", default=",".join(SOLVERS))
    ap.add_argument("--store", type=Path, default=Path("out/bench/meta_table.jsonl"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--table", type=Path, default=None, help="also write the tables here")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: the tables of the records already in the store")
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)

    from ftamp.benchmarks import problem_names
    from ftamp.benchmarks.harness import make_jobs, run_benchmark
    from ftamp.errors import InputError
    from ftamp.solvers import solver_names

    problems = [p for p in args.problems.split(",") if p]
    solvers = [s for s in args.solvers.split(",") if s]
    try:
        if args.seeds < 1:
            raise InputError("must be at least 1 (runs seeds 0..N-1)", field="--seeds",
                             value=args.seeds)
        if args.workers < 1:
            raise InputError("must be at least 1", field="--workers", value=args.workers)
        known_p, known_s = set(problem_names()), set(solver_names())
        for p in problems:
            if p not in known_p:
                raise InputError("unknown built-in problem", field="--problems", value=p)
        for s in solvers:
            if s not in known_s or s not in LABEL:
                raise InputError(f"not a solver of this table (one of {', '.join(SOLVERS)})",
                                 field="--solvers", value=s)
        make_jobs(problems, solvers, range(args.seeds), args.time_limit, trajectory=False)
    except InputError as exc:
        sys.stderr.write(f"meta_table: error: {exc}\n")
        return 2

    def progress(done, n, rec):
        if not args.quiet:
            res = rec.get("result") or {}
            sys.stderr.write(f"meta_table: {done}/{n} {rec['key']}: {rec['status']} "
                             f"{res.get('status', '')} {res.get('time_s', 0):.1f}s\n")
            sys.stderr.flush()

    if args.report_only:
        from ftamp.benchmarks.harness import job_key
        from ftamp.runner import read_records

        keys = {job_key(p, s, seed, args.time_limit, False) for p in problems for s in solvers
                for seed in range(args.seeds)}
        recs = [r for r in read_records(args.store) if r["key"] in keys] \
            if args.store.exists() else []
    else:
        recs = run_benchmark(problems, solvers, list(range(args.seeds)), args.time_limit,
                             args.store, workers=args.workers, progress=progress,
                             trajectory=False)
    text = format_meta_table(recs, problems, solvers, args.time_limit, trajectory=False)
    sys.stdout.write(text)
    if args.table is not None:
        args.table.parent.mkdir(parents=True, exist_ok=True)
        args.table.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
