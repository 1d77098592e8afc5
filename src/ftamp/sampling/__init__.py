"""Sampling many diverse solutions of one factored NLP: MCTS over assignment orders (thesis
ch. 6, "Learning Efficient Constraint Graph Sampling").

>>> from ftamp.sampling import SamplingProblem, generate_solutions, UCTPolicy, GenerateConfig
>>> problem = SamplingProblem.from_plan(domain, "pick B Q B_init;place B Q red_table")  # doctest: +SKIP
>>> result = generate_solutions(problem, UCTPolicy(), GenerateConfig(budget_s=10), seed=0)  # doctest: +SKIP
>>> len(result.samples), result.samples_per_s  # doctest: +SKIP

This layer sits on :mod:`ftamp.nlp` and :mod:`ftamp.pntc` only (no solvers, no torch).
"""

from ftamp.sampling.coverage import (CELL_SIZES, cell_sizes, mean_nearest_neighbour,
                                     nearest_neighbour_distances, normalised_coverage,
                                     projected_coverage)
from ftamp.sampling.mcts import (WARM_START_FORMAT, WARM_START_VERSION, GenerateConfig, Policy,
                                 RandomPolicy, Sample, SamplingResult, SequencePolicy, UCTPolicy,
                                 WarmStart, expert_joint, expert_keyframes, expert_one_by_one,
                                 generate_solutions, keyframe_order, one_by_one_order)
from ftamp.sampling.problem import SampleCheck, SamplingProblem, parse_plan
from ftamp.sampling.structure import (MAX_VARIABLES, AssignmentStructure, FactorSpec, PruneReason,
                                      PruningRules, TransitionGraph, VariableSpec)
from ftamp.sampling.transitions import ConditionalSampler, Operation, SamplerConfig, ambient_sample

__all__ = [
    "AssignmentStructure", "VariableSpec", "FactorSpec", "PruningRules", "PruneReason",
    "TransitionGraph", "MAX_VARIABLES", "SamplingProblem", "SampleCheck", "parse_plan",
    "ConditionalSampler", "SamplerConfig", "Operation", "ambient_sample", "GenerateConfig",
    "Sample", "SamplingResult", "Policy", "UCTPolicy", "SequencePolicy", "RandomPolicy",
    "WarmStart", "WARM_START_FORMAT", "WARM_START_VERSION", "generate_solutions",
    "expert_joint", "expert_one_by_one", "one_by_one_order", "expert_keyframes",
    "keyframe_order", "CELL_SIZES", "cell_sizes",
    "projected_coverage", "normalised_coverage", "nearest_neighbour_distances",
    "mean_nearest_neighbour",
]
