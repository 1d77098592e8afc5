"""NLP benchmark: keyframe NLPs with real Pandas solved by ours and by peer solvers.

Run ``python -m bench.nlp --help``. Problems live in :mod:`bench.nlp.problems`
(``PROBLEMS = {name: builder}``), rai's native KOMO reference in :mod:`bench.nlp.komo_pick_place`.
"""
