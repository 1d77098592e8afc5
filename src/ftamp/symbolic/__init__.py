"""Symbolic planning layer: SAS+ tasks, writers, Fast Downward / top-k planners, conflicts.

Knows nothing about geometry. Public API:

* :class:`SASTask` (``SASTask.builder()``), :class:`Variable`, :class:`Operator`,
  :class:`Effect`, :func:`validate_plan` -> :class:`PlanValidation`,
  :func:`eliminate_redundant_actions`;
* :func:`to_sas` (Fast Downward SAS+ v3 text), :func:`to_pddl` -> :class:`PDDLExport`;
* :func:`run_fast_downward` (:class:`FastDownwardConfig`) -> :class:`PlanResult` with a
  :class:`PlannerStatus`;
* :func:`topk_symk`, :func:`topk_forbiditerative` -> :class:`TopKResult`;
* :func:`forbid_sequence`, :func:`contains_sequence`.
"""

from ftamp.symbolic.downward import (LAMA_FIRST, SEARCH_CONFIGS, FastDownwardConfig, PlannerStatus,
                                     PlanResult, RejectedPlan, find_downward_binary,
                                     parse_plan_text, run_fast_downward, status_from_exit_code)
from ftamp.symbolic.forbid import contains_sequence, forbid_sequence, forbid_transition
from ftamp.symbolic.pddl_writer import PDDLExport, fact_predicate, pddl_action_name, to_pddl
from ftamp.symbolic.sas import (Effect, Fact, Operator, PartialState, PlanValidation, SASTask,
                                SASTaskBuilder, State, Variable, eliminate_redundant_actions, holds,
                                validate_plan)
from ftamp.symbolic.sas_writer import to_sas
from ftamp.symbolic.topk import TopKResult, find_symk_binary, topk_forbiditerative, topk_symk

__all__ = [
    "Effect", "Fact", "Operator", "PartialState", "PlanValidation", "SASTask", "SASTaskBuilder",
    "State", "Variable", "holds", "validate_plan", "eliminate_redundant_actions", "to_sas", "to_pddl", "PDDLExport",
    "fact_predicate", "pddl_action_name", "PlannerStatus", "PlanResult", "RejectedPlan",
    "FastDownwardConfig", "SEARCH_CONFIGS", "LAMA_FIRST", "find_downward_binary",
    "run_fast_downward", "parse_plan_text", "status_from_exit_code", "TopKResult",
    "find_symk_binary", "topk_symk", "topk_forbiditerative", "forbid_sequence",
    "contains_sequence", "forbid_transition",
]
