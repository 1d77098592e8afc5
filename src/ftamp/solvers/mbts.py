"""Multi-Bound Tree Search (Toussaint & Lopes 2017; thesis background, "Multi-Bound Tree Search").

A breadth-first tree over discrete states from s_0 (each branch a sequence of actions) and four
queues processed round-robin: expansion (BFS), the Pose bound, the Keyframes bound and the
Trajectory NLP. Goal nodes are promoted to the bound queues; a node that passes both bounds goes
to trajectory optimisation. An infeasible prefix prunes every node below it.

Variants (thesis ch. 4, Baselines): ``mbts_0`` checks nothing on intermediate nodes; ``mbts_1``
checks the Pose bound and ``mbts_2`` the Keyframes bound of an intermediate node before
expanding it. ``mbts`` is ``mbts_0``, which the thesis found the strongest of the three.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from ftamp.pntc.builder import build_graph
from ftamp.pntc.relax import keyframes_nlp, pose_nlp
from ftamp.solution import Solution, SolveStatus
from ftamp.solvers.conflicts import Oracle
from ftamp.solvers.context import RunContext, Solver
from ftamp.solvers.options import MBTSOptions
from ftamp.solvers.planning import plan_once
from ftamp.solvers.trajectory import finish_with_trajectory
from ftamp.symbolic import PlannerStatus

__all__ = ["MultiBoundTreeSearch"]


@dataclass(eq=False)
class _Node:
    state: tuple
    plan: tuple
    parent: "_Node | None" = None
    pruned: bool = False
    children: list = field(default_factory=list)

    def is_pruned(self) -> bool:
        n = self
        while n is not None:
            if n.pruned:
                return True
            n = n.parent
        return False


DESCRIPTIONS = {0: "Multi-Bound Tree Search, bounds on complete plans only",
                1: "Multi-Bound Tree Search, Pose bound before expanding a node",
                2: "Multi-Bound Tree Search, Keyframes bound before expanding a node"}


class MultiBoundTreeSearch(Solver):
    default_options = MBTSOptions()

    def __init__(self, variant: int = 0, name: str | None = None,
                 options: MBTSOptions | None = None):
        if variant not in DESCRIPTIONS:
            raise ValueError(f"MBTS variant must be 0, 1 or 2, got {variant!r}")
        self.variant = variant
        self.name = name or f"mbts_{variant}"
        self.description = DESCRIPTIONS[variant]
        if options is not None:
            self.default_options = options

    def _solve(self, domain, ctx: RunContext) -> Solution:
        dl, stats = ctx.deadline, ctx.stats
        # the tree search cannot tell an unreachable goal from a deep one: ask the task
        # planner once (milliseconds) before growing the tree
        res = plan_once(domain.task, ctx)
        if res.status is not PlannerStatus.SOLVED:
            return ctx.planner_failed(res.status)
        oracle = Oracle(ctx)
        task = domain.task
        max_depth = ctx.options.max_depth
        root = _Node(task.init, ())
        expand: deque[_Node] = deque([root])
        pose_q: deque[_Node] = deque()
        kf_q: deque[_Node] = deque()
        traj_q: deque[_Node] = deque()
        graphs: dict = {}

        def graph(node):
            g = graphs.get(node.plan)
            if g is None:
                g = build_graph(domain, list(node.plan))
                graphs[node.plan] = g
            return g

        def pose_ok(node) -> bool:
            """Pose bound of the node's last keyframe (earlier ones were checked on the way
            for mbts_1; for complete plans all keyframes are checked)."""
            g = graph(node)
            ks = [g.K] if self.variant == 1 and not task.is_goal(node.state) else range(1, g.K + 1)
            for k in ks:
                if not oracle.feasible(pose_nlp(g, k)):
                    _prune_prefix(node, k)
                    return False
            return True

        def kf_ok(node) -> bool:
            g = graph(node)
            return oracle.feasible(keyframes_nlp(g))

        while not dl.expired and (expand or pose_q or kf_q or traj_q):
            # 1. expansion (BFS)
            if expand:
                node = expand.popleft()
                if not node.is_pruned():
                    ok = True
                    if node.plan and not task.is_goal(node.state) and self.variant == 1:
                        ok = pose_ok(node)
                    elif node.plan and not task.is_goal(node.state) and self.variant == 2:
                        ok = kf_ok(node)
                        if not ok:
                            node.pruned = True
                    if ok and task.is_goal(node.state):
                        pose_q.append(node)
                        stats.plans_tried += 1
                        ctx.report("plan", plan=list(node.plan))
                    elif ok and len(node.plan) < max_depth:
                        for op in task.applicable_operators(node.state):
                            child = _Node(task.successor(node.state, op), node.plan + (op.name,), node)
                            node.children.append(child)
                            expand.append(child)
            # 2. pose bound
            if pose_q and not dl.expired:
                node = pose_q.popleft()
                if not node.is_pruned() and pose_ok(node):
                    kf_q.append(node)
            # 3. keyframes bound
            if kf_q and not dl.expired:
                node = kf_q.popleft()
                if not node.is_pruned():
                    if kf_ok(node):
                        traj_q.append(node)
                    else:
                        node.pruned = True
            # 4. trajectory
            if traj_q and not dl.expired:
                node = traj_q.popleft()
                g = graph(node)
                res = oracle.result(keyframes_nlp(g))
                if res is not None and res.feasible:
                    motion = finish_with_trajectory(domain, list(node.plan), res.values, ctx)
                    if motion is not None:
                        ctx.report("solved", plan=list(node.plan))
                        return ctx.finish(SolveStatus.SOLVED, plan=list(node.plan), motion=motion)
                node.pruned = True
        if dl.expired:
            return ctx.finish(SolveStatus.TIMEOUT, "no plan within the time limit")
        return ctx.finish(SolveStatus.NO_PLAN, f"search tree exhausted (depth ≤ {max_depth})")


def _prune_prefix(node: _Node, k: int) -> None:
    """Mark the ancestor at depth k (prefix of length k) infeasible."""
    n = node
    while n is not None and len(n.plan) > k:
        n = n.parent
    if n is not None:
        n.pruned = True


