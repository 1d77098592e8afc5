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
from ftamp.solvers.base import SolverConfig, planner_failure_solution, run_guarded
from ftamp.solvers.conflicts import Oracle
from ftamp.solvers.registry import register
from ftamp.solvers.single_plan import _nlp_cfg, finish_with_trajectory, plan_once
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


class MultiBoundTreeSearch:
    def __init__(self, variant: int = 0, max_depth: int | None = None, name: str | None = None):
        self.variant = variant
        self.name = name or f"mbts_{variant}"
        self.max_depth = max_depth
        self.description = {0: "Multi-Bound Tree Search, bounds on complete plans only",
                            1: "Multi-Bound Tree Search, Pose bound before expanding a node",
                            2: "Multi-Bound Tree Search, Keyframes bound before expanding a node"}[variant]

    def solve(self, domain, config: SolverConfig | None = None, progress=None, *,
              problem_name: str = "") -> Solution:
        return run_guarded(self, domain, config, progress, problem_name)

    def _solve(self, domain, cfg, dl, stats, progress, problem_name) -> Solution:
        # the tree search cannot tell an unreachable goal from a deep one: ask the task
        # planner once (milliseconds) before growing the tree
        res = plan_once(domain.task, cfg, dl, stats)
        if res.status is not PlannerStatus.SOLVED:
            return planner_failure_solution(self, problem_name, cfg, stats, dl, res.status)
        oracle = Oracle(_nlp_cfg(cfg, dl), cfg.restarts, cfg.seed, stats, dl)
        task = domain.task
        max_depth = self.max_depth or int(cfg.options.get("max_depth", 40))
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

        def report(event, **kw):
            if progress is not None:
                progress({"event": event, "elapsed": dl.elapsed, "limit": cfg.time_limit,
                          "nlp_count": stats.nlp_calls, "plans": stats.plans_tried, **kw})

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
                        report("plan", plan=list(node.plan))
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
                    sol = finish_with_trajectory(domain, list(node.plan), res.values, cfg, dl, stats,
                                                 problem=problem_name, solver=self.name)
                    if sol is not None:
                        sol.time_s = dl.elapsed
                        sol.stats = stats.to_dict()
                        report("solved", plan=list(node.plan))
                        return sol
                node.pruned = True
        status = SolveStatus.TIMEOUT if dl.expired else SolveStatus.NO_PLAN
        return Solution(problem_name, self.name, cfg.seed, status, stats=stats.to_dict(),
                        time_s=dl.elapsed,
                        message="no plan within the time limit" if dl.expired else
                        f"search tree exhausted (depth ≤ {max_depth})")


def _prune_prefix(node: _Node, k: int) -> None:
    """Mark the ancestor at depth k (prefix of length k) infeasible."""
    n = node
    while n is not None and len(n.plan) > k:
        n = n.parent
    if n is not None:
        n.pruned = True


for _v in (0, 1, 2):
    register(f"mbts_{_v}", MultiBoundTreeSearch(_v).description, lambda _v=_v: MultiBoundTreeSearch(_v))
register("mbts", "Multi-Bound Tree Search (= mbts_0, the strongest variant in the thesis)",
         lambda: MultiBoundTreeSearch(0, name="mbts"))
