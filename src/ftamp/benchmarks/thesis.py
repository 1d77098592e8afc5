"""The thesis' published numbers that our benchmark tables stand beside (thesis ch. 4 and 5).

FNPP_trng CPU time [s] and NLP count per problem (single core i7-1165G7, the authors' C++);
plan lengths N0 (ignoring geometry) and N (shortest geometrically feasible plan found).
"""

FNPP_TRNG = {  # name: (time_s, nlps, N0, N)
    "work_1": (5.3, 55, 2, 4), "work_2": (16.7, 87, 4, 6), "work_3": (21.4, 86, 4, 6),
    "work_4": (55.4, 270, 8, 10), "work_5": (76.8, 309, 8, 11),
    "lab_1": (3.3, 28, 2, 3), "lab_2": (2.1, 21, 2, 3), "lab_3": (3.2, 24, 4, 5),
    "lab_4": (6.3, 60, 4, 9), "lab_5": (19.0, 83, 12, 17),
    "field_1": (3.1, 16, 2, 4), "field_2": (6.3, 52, 2, 6), "field_3": (11.7, 79, 4, 8),
    "field_4": (13.5, 76, 6, 10), "field_5": (51.4, 262, 6, 11),
}
#: the thesis' whole ch. 5 table (10 seeds, 100 s): per problem and solver (time_s, NLPs), mean
#: over the runs; None: "fails" (no solution within 100 s in at least 70 % of the runs)
TABLE_5_SOLVERS = ("one_way", "mbts", "fnpp_t", "fnpp_tr", "fnpp_trn", "fnpp_trng")
TABLE_5 = {
    "work_1": ((8.2, 77), (23.5, 371), (5.7, 50.8), (5.7, 53), (5.6, 60.8), (5.3, 55.2)),
    "work_2": (None, None, None, (22.7, 113), (19.7, 94.7), (16.7, 86.8)),
    "work_3": (None, None, None, (19.1, 105), (22.1, 95.6), (21.4, 86.1)),
    "work_4": (None, None, None, (53.1, 282), (56.4, 307), (55.4, 270)),
    "work_5": (None, None, None, None, (76.0, 355), (76.8, 309)),
    "lab_1": ((7.1, 25), (4.1, 25), (4.5, 21), (3.2, 25), (3.3, 30), (3.3, 28)),
    "lab_2": ((3.1, 12), (3.7, 28.9), (5.5, 32), (4.3, 46), (2.1, 23), (2.1, 21)),
    "lab_3": ((8.4, 19), (18.5, 34), (5.9, 26), (3.1, 23), (3.3, 25), (3.2, 24)),
    "lab_4": (None, None, None, None, (6.5, 70), (6.3, 60.1)),
    "lab_5": (None, None, None, (18.7, 87), (19.1, 93), (19.0, 83)),
    "field_1": ((7.0, 19), (15.3, 90), (5.7, 19), (2.9, 14.1), (2.6, 16), (3.1, 16)),
    "field_2": (None, None, None, (6.1, 46), (6.3, 53), (6.3, 52.5)),
    "field_3": (None, None, None, (11.7, 75), (12.3, 84), (11.7, 78.6)),
    "field_4": (None, None, None, (13.2, 67), (13.6, 77), (13.5, 76)),
    "field_5": (None, None, None, (56.5, 282), (50.7, 289), (51.4, 262)),
}


def table_5(problem: str, solver: str):
    """The thesis' (time_s, NLPs) of ``solver`` on ``problem``; None where it fails; KeyError
    where the thesis has no such cell (``mbts_1`` etc. count as ``mbts``' cell only for mbts)."""
    return TABLE_5[problem][TABLE_5_SOLVERS.index(solver)]


#: problems the thesis' baselines (One-way top-k and MBTS) solve; they fail on the others
BASELINES_SOLVE = {"work_1", "lab_1", "lab_2", "lab_3", "field_1"}
#: "real-world-like" runs (FNPP, s)
REAL_WORLD = {"tower_6": 2.8, "remove2_stack4": 8.8, "hanoi_tower": 9.4, "remove_transfer": 27.2}
#: total time of FNPP_trng on the 15 problems as the issue states it; the thesis' own table
#: sums to 295.5 s (sum of TABLE_5's last column), so 283 s is the stricter target
FNPP_TOTAL_15 = 283.0

#: thesis ch. 4 (Diverse Planning), mean time [s] / Pose-NLP calls / Keyframes-NLP calls per
#: solver; None: not solved. Columns: mbts_0, diverse_n1_eager, diverse_n4_eager, diverse_n4_meta
DIVERSE = {
    "blocks_0": ((19.4, 12.0, 3.0), (43.7, 19.9, 6.5), (41.8, 17.5, 6.5), (41.3, 17.5, 2.8)),
    "blocks_1": (None, (44.8, 18.0, 5.0), (44.0, 17.1, 4.8), (46.5, 17.1, 1.7)),
    "blocks_2": (None, (82.6, 17.0, 4.0), (60.4, 12.6, 2.4), (70.9, 12.6, 1.4)),
    "blocks_3": (None, (111, 17.0, 3.4), (104, 21.7, 5.4), (80.2, 20.8, 2.1)),
    "blocks_4": (None, (200, 27.1, 6.1), (160, 19.3, 3.3), (139, 17.8, 1.3)),
    "hanoi_0": ((10.4, 13.0, 4.0), (7.0, 7.0, 3.0), (10.0, 8.0, 3.7), (9.1, 8.6, 2.9)),
    "hanoi_1": ((34.7, 34.0, 6.0), (27.0, 17.0, 8.0), (18.7, 13.5, 5.1), (13.8, 14.0, 3.4)),
    "push_1": ((41.9, 55.8, 1.0), (17.1, 14.0, 4.0), (24.4, 17.3, 5.3), (24.9, 18.7, 3.8)),
    "push_2": ((50.0, 64.0, 1.0), (49.5, 37.0, 13.2), (37.1, 23.2, 7.2), (34.3, 24.3, 3.2)),
    "push_3": ((27.7, 38.0, 1.0), (14.4, 11.0, 3.0), (26.1, 17.9, 5.8), (21.1, 17.3, 2.9)),
    "push_4": ((75.9, 104, 2.0), (71.3, 41.2, 15.2), (32.6, 20.3, 5.9), (30.6, 21.3, 3.1)),
    "push_5": ((111, 144, 1.0), (20.4, 17.0, 5.0), (30.8, 23.7, 7.4), (29.4, 24.4, 3.2)),
    "push_6": ((117, 142, 1.0), (64.5, 50.0, 17.1), (45.4, 29.2, 9.2), (45.1, 31.8, 4.6)),
    "push_7": (None, (68.6, 51.3, 19.0), (79.1, 52.6, 18.0), (70.4, 53.0, 7.4)),
    "push_8": ((78.3, 92.0, 1.0), (17.0, 13.0, 3.0), (32.4, 26.0, 7.8), (32.8, 28.2, 4.1)),
    "push_9": ((248, 423, 2.5), (63.3, 45.0, 16.0), (46.2, 32.5, 10.4), (49.8, 39.7, 5.3)),
    "push_10": ((12.7, 16.0, 1.0), (12.8, 9.0, 3.0), (13.8, 10.4, 3.3), (13.2, 10.5, 1.6)),
    "push_11": (None, (61.1, 25.5, 10.7), (26.0, 13.4, 3.8), (30.5, 16.7, 2.6)),
}
DIVERSE_SOLVERS = ("mbts_0", "diverse_n1_eager", "diverse_n4_eager", "diverse_n4_meta")
DIVERSE_TOTALS = {"mbts_0": 827, "diverse_n1_eager": 976, "diverse_n4_eager": 833,
                  "diverse_n4_meta": 783}  #: thesis totals [s] over the problems each solves
