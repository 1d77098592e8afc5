"""FNPP_trng with a given Fast Downward search (plan order) on given problems, keyframes only.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/planner_order.py --search astar-ff wastar-ff \
        --problems lab_1,...,work_5 --time-limit 100

Prints per problem and search: status, time, plans tried, NLPs, planner time, plan length.
"""

import argparse

from ftamp.api import solve


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--search", nargs="+", default=["astar-ff", "wastar-ff"],
                    help="keys of ftamp.symbolic.SEARCH_CONFIGS or raw Fast Downward configs")
    ap.add_argument("--problems", default="field_2")
    ap.add_argument("--time-limit", type=float, default=100.0)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    for p in a.problems.split(","):
        for search in a.search:
            sol = solve(p, solver="fnpp_trng", seed=a.seed, time_limit=a.time_limit,
                        trajectory=False, options={"planner_search": search})
            st = sol.stats
            print(f"{p:10s} {search[:40]:40s} {sol.status:8s} {sol.time_s:6.1f} s  plans "
                  f"{st.get('plans_tried')}  NLPs {st.get('nlp_calls')}  planner "
                  f"{st.get('planner_time', 0):.1f} s  length {len(sol.plan)}", flush=True)


if __name__ == "__main__":
    main()
