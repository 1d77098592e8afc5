"""Greedy action elimination: the result is a valid plan, a subsequence of the input, never
longer, and a put-down-and-pick-up-again detour is removed."""

import pytest

from ftamp.errors import InputError
from ftamp.symbolic import SASTask, eliminate_redundant_actions, validate_plan
from ftamp.symbolic.examples import random_task

from tests.symbolic.test_forbid_sequence import plans_up_to


def _detour_task() -> SASTask:
    b = SASTask.builder("detour")
    b.add_variable("pos_x", ["a", "hand", "b"])
    b.set_init({"pos_x": "a"})
    b.set_goal({"pos_x": "b"})
    for src, dst in (("a", "hand"), ("hand", "a"), ("hand", "b"), ("b", "hand")):
        b.add_operator(f"move {src} {dst}", pre={"pos_x": src}, eff={"pos_x": dst})
    return b.build()


def test_detour_is_removed():
    t = _detour_task()
    plan = ["move a hand", "move hand a", "move a hand", "move hand b", "move b hand", "move hand b"]
    assert validate_plan(t, plan).valid
    assert eliminate_redundant_actions(t, plan) == ["move a hand", "move hand b"]


def test_invalid_input_plan_is_refused():
    with pytest.raises(InputError, match="not a valid plan: step 0: operator 'move hand b' not applicable"):
        eliminate_redundant_actions(_detour_task(), ["move hand b"])


def _is_subsequence(short, long) -> bool:
    it = iter(long)
    return all(any(x == y for y in it) for x in short)


@pytest.mark.parametrize("seed", range(60))
def test_result_is_a_valid_subsequence_on_random_tasks(seed):
    t = random_task(seed)
    for plan, _ in plans_up_to(t, 5)[:40]:
        short = eliminate_redundant_actions(t, plan)
        assert validate_plan(t, short).valid
        assert len(short) <= len(plan) and _is_subsequence(short, plan)
        # a fixed point: nothing more to eliminate
        assert eliminate_redundant_actions(t, short) == short
