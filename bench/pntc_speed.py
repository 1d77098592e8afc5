"""Speed of the PNTC pipeline: task-planner call on a Lab task, building the factored NLP of a
12-action plan, and keyframe + trajectory solves of the worked examples.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/pntc_speed.py
"""

from __future__ import annotations

import statistics
import time

from ftamp.benchmarks import problem_path
from ftamp.nlp import solve
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import solve_keyframes_then_trajectory
from ftamp.scene import load_problem
from ftamp.symbolic import run_fast_downward, to_sas

TOWER6_PLAN = ("pick block1 W block1_init", "place block1 W goal_mid", "pick block2 W block2_init",
               "pick block4 Q block4_init", "place block4 Q block1", "place block2 W block4",
               "pick block3 W block3_init", "pick block5 Q block5_init", "place block5 Q block2",
               "pick block6 Q block6_init", "place block3 W block5", "place block6 Q block3")


def med(f, n):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main() -> None:
    lab = domain_from_problem(load_problem(problem_path("lab_3")))
    sas = to_sas(lab.task)
    t_fd = med(lambda: run_fast_downward(lab.task, sas_text=sas), 20)
    print(f"planner call, lab_3 ({len(lab.task.operators)} operators), lama-first: {t_fd * 1e3:.1f} ms")
    tower = domain_from_problem(load_problem(problem_path("tower_6")))
    t_kf = med(lambda: build_graph(tower, TOWER6_PLAN), 5)
    g = build_graph(tower, TOWER6_PLAN)
    print(f"build G(12-action tower plan), keyframes: {t_kf * 1e3:.0f} ms  ({g.nlp})")
    t_tr = med(lambda: build_graph(tower, TOWER6_PLAN, BuildOptions(trajectories=True)), 3)
    gt = build_graph(tower, TOWER6_PLAN, BuildOptions(trajectories=True))
    print(f"build G(12-action tower plan), with trajectories: {t_tr * 1e3:.0f} ms  ({gt.nlp})")
    for name, plan in (("pick_place", ["pick B Q B_init", "place B Q red_table"]),
                       ("two_robot_stack", ["pick B Q B_init", "handover B Q W", "place B W A"])):
        dom = domain_from_problem(load_problem(problem_path(name)))
        kf_times, tr_times = [], []
        for seed in range(3):
            gg = build_graph(dom, plan, BuildOptions(trajectories=True))
            kf, tr = solve_keyframes_then_trajectory(gg, seed=seed)
            if kf is not None:
                kf_times.append(kf.time_s)
            if tr is not None and tr.feasible:
                tr_times.append(tr.time_s)
        print(f"{name}: keyframes {statistics.median(kf_times) * 1e3:.0f} ms, trajectory "
              f"{statistics.median(tr_times):.2f} s (median of {len(tr_times)} feasible of 3 seeds)")
    # the 12-action tower keyframes from random starts
    ts, ok = [], 0
    for seed in range(5):
        r = solve(g.nlp, seed=seed)
        ts.append(r.time_s)
        ok += r.feasible
    print(f"tower_6 12-action keyframe NLP: {ok}/5 feasible, median {statistics.median(ts):.2f} s")


if __name__ == "__main__":
    main()
