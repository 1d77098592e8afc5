"""Metareasoning for conflict extraction (thesis ch. 4, "Metareasoning for Conflict Extraction").

The search for the shortest infeasible prefix of a plan π as an MDP over ranges. A state
``⟨l, u⟩`` (1 <= l <= u <= |π|) says: π|_u is known infeasible and π|_{l-1} feasible, so the
shortest infeasible prefix has a length in ``[l, u]``. (The thesis writes the range with ``l``
the feasible length itself and terminal states ``⟨l, l⟩``; both cannot hold at once, so here
``l`` is the smallest *candidate* length, which makes ``⟨l, l⟩`` the converged search.)

* terminal ``⟨l, l⟩``: reward ``R(l)`` (adding the conflict π|_l);
* *stop* in ``⟨l, u⟩``: to ``⟨u, u⟩`` (add π|_u now);
* *check* ``m`` (``l <= m < u``): cost ``c``; feasible with probability ``p_f(m)`` → ``⟨m+1, u⟩``,
  else ``⟨l, m⟩``.

So there are ``u - l + 1`` actions, as in the thesis. The thesis measures reward and cost in
feasibility checks; its MDP text lists the terminal reward only, which would make checking
always worth it, so each check costs ``c`` (default 1). No loops: values by dynamic programming
over growing gaps ``u - l``.

Data-driven estimates from the cache ``C`` of checked prefixes: r̂(τ) = (1 + #{π' ∈ C : τ prefix
of π'}) / (1 + |C|) and p̂_f(k) = feasible / checked among the cached prefixes of length ``k``
(``prior`` when none). The reward of a conflict in checks is ``R(k) = scale · r̂(π|_k)`` with
``scale = |C|`` by default: about the number of the checks done so far that the conflict would
have made unnecessary.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

__all__ = ["MetaDecision", "solve_range_mdp", "reward_estimate", "feasibility_rates"]


@dataclass(frozen=True)
class MetaDecision:
    """The optimal first action in ``⟨l, u⟩``: ``check`` is the prefix length to check next, or
    ``None`` to stop (add π|_u); ``value`` the optimal expected utility; ``values`` the value
    function over the sub-ranges, ``{(l, u): V}``."""

    check: int | None
    value: float
    values: Mapping[tuple[int, int], float]

    def __repr__(self) -> str:
        return f"MetaDecision(check={self.check}, value={self.value:.4g})"


def solve_range_mdp(l0: int, u0: int, reward: Callable[[int], float],
                    p_feasible: Callable[[int], float], check_cost: float = 1.0) -> MetaDecision:
    """Optimal policy at ``⟨l0, u0⟩`` by dynamic programming. Ties: stopping beats checking and a
    smaller ``m`` beats a larger one (deterministic)."""
    if not 1 <= l0 <= u0:
        raise ValueError(f"need 1 <= l <= u, got <{l0}, {u0}>")
    R = {k: float(reward(k)) for k in range(l0, u0 + 1)}
    P = {k: min(1.0, max(0.0, float(p_feasible(k)))) for k in range(l0, u0)}
    V: dict[tuple[int, int], float] = {}
    best: dict[tuple[int, int], int | None] = {}
    for gap in range(0, u0 - l0 + 1):
        for l in range(l0, u0 - gap + 1):
            u = l + gap
            v, a = R[u], None
            for m in range(l, u):
                q = -check_cost + P[m] * V[(m + 1, u)] + (1.0 - P[m]) * V[(l, m)]
                if q > v + 1e-12:
                    v, a = q, m
            V[(l, u)] = v
            best[(l, u)] = a
    return MetaDecision(best[(l0, u0)], V[(l0, u0)], V)


def reward_estimate(prefix: Sequence[str], cache: Iterable[Sequence[str]]) -> float:
    """r̂(τ): the fraction of cached prefixes that start with ``prefix``, +1 smoothing."""
    tau = tuple(prefix)
    n = 0
    total = 0
    for c in cache:
        total += 1
        if len(c) >= len(tau) and tuple(c[:len(tau)]) == tau:
            n += 1
    return (n + 1) / (total + 1)


def feasibility_rates(outcomes: Iterable[tuple[int, bool]], prior: float = 0.5
                      ) -> Callable[[int], float]:
    """p̂_f by prefix length from ``(length, feasible)`` pairs; ``prior`` for unseen lengths."""
    seen: dict[int, list[int]] = {}
    for k, ok in outcomes:
        s = seen.setdefault(int(k), [0, 0])
        s[0] += int(bool(ok))
        s[1] += 1

    def p(k: int) -> float:
        s = seen.get(int(k))
        return prior if not s else s[0] / s[1]
    return p
