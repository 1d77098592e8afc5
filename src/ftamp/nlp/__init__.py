"""Factored nonlinear programs: variables × typed constraint factors, and their solver."""

from ftamp.nlp.assembly import Assembly, Evaluation
from ftamp.nlp.compact import CompactedNLP, compact
from ftamp.nlp.factor import EvalContext, Equal, Factor, Kind, LinearIneq, QuadraticCost, Ref
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.jacobian_check import JacobianCheck, check_factor_jacobian
from ftamp.nlp.solver import ALConfig, AugmentedLagrangian, NLPResult, NLPStatus, sample_values, solve
from ftamp.nlp.values import Values
from ftamp.nlp.variable import Variable, VarType

__all__ = [
    "Assembly", "Evaluation", "CompactedNLP", "compact", "EvalContext", "Equal", "Factor", "Kind",
    "LinearIneq", "QuadraticCost", "Ref", "FactoredNLP", "JacobianCheck", "check_factor_jacobian",
    "ALConfig", "AugmentedLagrangian", "NLPResult", "NLPStatus", "sample_values", "solve", "Values",
    "Variable", "VarType",
]
