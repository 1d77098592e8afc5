"""The thesis' published numbers that our benchmark tables stand beside (SYSTEMS.md, ch. 5).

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
#: problems the thesis' baselines (One-way top-k and MBTS) solve; they fail on the others
BASELINES_SOLVE = {"work_1", "lab_1", "lab_2", "lab_3", "field_1"}
#: "real-world-like" runs (FNPP, s)
REAL_WORLD = {"tower_6": 2.8, "remove2_stack4": 8.8, "hanoi_tower": 9.4, "remove_transfer": 27.2}
FNPP_TOTAL_15 = 283.0  #: total time of FNPP_trng on the 15 problems
