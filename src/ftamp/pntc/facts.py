"""The facts a rule of Π reads while it builds one factor.

A rule looks at the partial states of one or two steps (or of a run of steps, for a push) and
records every fact it depends on, so that the factor can be traced back to the sequence of
partial states that generates it. Some rules also depend on where the sequence *starts*: a
contact exception at step 0 needs "nothing before step 0", which holds in G(<s_0..s_K>) only;
such a factor is *anchored* (see :attr:`Facts.anchored`).
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["Facts"]


class Facts:
    """Facts read by a rule: ``by_step[k][var] = value``, plus ``anchored`` when the rule
    also depends on being at the start (or end) of the full state sequence.

    Mutable on purpose: a rule fills it while it walks the kinematic chains and the parents of
    an object; :class:`~ftamp.pntc.provenance.Provenance` keeps the frozen form."""

    __slots__ = ("by_step", "anchored")

    def __init__(self, by_step: Mapping[int, Mapping[str, str]] | None = None,
                 anchored: bool = False) -> None:
        self.by_step: dict[int, dict[str, str]] = {k: dict(v) for k, v in (by_step or {}).items()}
        self.anchored = bool(anchored)

    def note(self, k: int, var: str, value: str) -> None:
        """Record that the rule read ``var = value`` at step ``k``."""
        self.by_step.setdefault(k, {})[var] = value

    def copy(self) -> Facts:
        return Facts(self.by_step, self.anchored)

    def merged(self, other: Facts) -> Facts:
        """The facts of both rules' reads (``other``'s values win on a shared variable; both
        read the same state, so they agree); anchored when either is."""
        out = self.copy()
        for k, v in other.by_step.items():
            out.by_step.setdefault(k, {}).update(v)
        out.anchored = self.anchored or other.anchored
        return out

    def frozen(self) -> tuple:
        """``((step, ((var, value), ...)), ...)``, sorted: the form a provenance stores."""
        return tuple(sorted((k, tuple(sorted(v.items()))) for k, v in self.by_step.items()))

    def __repr__(self) -> str:
        return f"Facts({self.by_step!r}, anchored={self.anchored})"
