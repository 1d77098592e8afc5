"""Sampling many diverse solutions of one factored NLP: MCTS over assignment orders (thesis
ch. 6, "Learning Efficient Constraint Graph Sampling"). This layer sits on :mod:`ftamp.nlp` and
:mod:`ftamp.pntc` only (no solvers, no torch)."""

from ftamp.sampling.problem import SampleCheck, SamplingProblem, parse_plan
from ftamp.sampling.structure import (MAX_VARIABLES, AssignmentStructure, FactorSpec, PruneReason,
                                      PruningRules, TransitionGraph, VariableSpec)

__all__ = [
    "AssignmentStructure", "VariableSpec", "FactorSpec", "PruningRules", "PruneReason",
    "TransitionGraph", "MAX_VARIABLES", "SamplingProblem", "SampleCheck", "parse_plan",
]
