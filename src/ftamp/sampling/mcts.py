"""Generating many full samples: the MDP over assignment sequences and UCT (thesis ch. 6,
Algorithm "generate solutions", "Choosing Computational Operations with Monte-Carlo Tree
Search", "Family of Problems and Tree Warm Start").

:func:`generate_solutions` is the chapter's algorithm: until the compute budget is spent, start
from the empty assignment, let a *policy* choose the next assignment state among the pruned
transitions, execute the operation, and on success go on until every variable has a value;
each full sample is then checked on every factor of the keyframe NLP before it is kept.

The policies: :class:`UCTPolicy` (*Tree*; *Tree-warm* with a :class:`WarmStart`),
:class:`SequencePolicy` (a fixed order: *Expert 1* = every variable jointly,
*Expert 2* = one variable at a time, *Expert 3* = one keyframe at a time), :class:`RandomPolicy` (*Rand*: uniform among the pruned
transitions, no learning).

Rewards. A transition costs ``r_t`` (its compute time); reaching the full assignment earns
``r_g = 1``; a node's value is ``Q = (1−λ)·P(goal) − λ·E[cost to the end]`` with
``λ = 1/(ĉ+1)``. ``ĉ`` is the running estimate of the compute cost *of one valid sample* (all
cost so far / samples so far; all cost so far before the first): then ``Q/(1−λ) = P − C/ĉ``,
Dinkelbach's scalarisation of the ratio "samples per second", whose optimum is the order that
maximises the sample rate — the chapter's claim for its λ. Reading ``ĉ`` as the mean cost of a
*rollout* (failed ones included) has a degenerate fixed point: a cheap first step that always
fails downstream scores near 0 and beats every order that succeeds at above-average cost (seen
on pick_place: ``∅ → {Q_2}`` chosen 136 times in 20 s, nothing after it ever succeeding). Each
node keeps the sums of its rollouts' goal indicators and costs, so ``Q`` always uses the
current ``λ``. UCT picks the child maximising ``Q + c·(1−λ)·√(ln M / m)`` (``c`` in units of
the goal reward ``1−λ``).

The cost of an operation is, by default, a model of its time from its *work* (a fixed part plus
the solver's residual evaluations × the subproblem's rows, in seconds): then every decision is a
function of the seed alone, and a run with the same seed repeats the same operations — a wall-clock
budget only decides how many. ``cost="time"`` uses the measured wall time, as the thesis does
(decisions then depend on the machine's timing).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ftamp.errors import InputError
from ftamp.nlp.values import Values
from ftamp.sampling.problem import SamplingProblem
from ftamp.sampling.structure import AssignmentStructure, PruningRules, TransitionGraph
from ftamp.sampling.transitions import ConditionalSampler, Operation, SamplerConfig

__all__ = ["GenerateConfig", "Sample", "SamplingResult", "Policy", "UCTPolicy", "SequencePolicy",
           "RandomPolicy", "WarmStart", "WARM_START_FORMAT", "WARM_START_VERSION",
           "generate_solutions", "expert_joint", "expert_one_by_one", "one_by_one_order",
           "expert_keyframes", "keyframe_order"]

WARM_START_FORMAT = "ftamp-mcts-warmstart"
WARM_START_VERSION = 1

Progress = Callable[[dict], None]


@dataclass(frozen=True)
class GenerateConfig:
    """Budget and rewards of :func:`generate_solutions`."""

    #: wall-clock seconds for the whole run, the policy's overhead included (10)
    budget_s: float = 10.0
    #: stop after this many rollouts (None: the budget alone)
    max_rollouts: int | None = None
    #: stop after this many valid samples (None: the budget alone)
    max_samples: int | None = None
    #: cost of an operation: ``"work"`` (deterministic) or ``"time"`` (measured wall time)
    cost: str = "work"
    #: ``cost="work"``: an operation costs ``seconds_per_operation + seconds_per_work × work``
    #: (work = evaluations × rows) — fitted on pick_place's operations (2-core VM: 19–28 µs per
    #: evaluation × row for the collision-heavy ones, ~3 ms fixed for the light ones)
    seconds_per_work: float = 2.5e-5
    #: the fixed part of an operation's cost when ``cost="work"`` (3e-3)
    seconds_per_operation: float = 3e-3
    #: the conditional sampling operations
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    #: pruning of the transitions the policies choose from
    pruning: PruningRules = field(default_factory=PruningRules)

    def __post_init__(self) -> None:
        b = self.budget_s
        if isinstance(b, bool) or not isinstance(b, (int, float)) or not (0 < b < float("inf")):
            raise InputError("the budget must be a positive, finite number of seconds",
                             field="budget_s", value=b, has_value=True)
        for k in ("max_rollouts", "max_samples"):
            v = getattr(self, k)
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
                raise InputError(f"{k} must be a positive integer or None", field=k, value=v)
        if self.cost not in ("work", "time"):
            raise InputError("cost must be 'work' or 'time'", field="cost", value=self.cost)
        if not self.seconds_per_work > 0:
            raise InputError("seconds_per_work must be positive", field="seconds_per_work",
                             value=self.seconds_per_work)
        if not self.seconds_per_operation >= 0:
            raise InputError("seconds_per_operation must be non-negative",
                             field="seconds_per_operation", value=self.seconds_per_operation)

    def operation_cost(self, op: "Operation") -> float:
        """The cost ``r_t`` of an executed operation, in seconds."""
        if self.cost == "time":
            return op.time_s
        return self.seconds_per_operation + self.seconds_per_work * op.work


@dataclass(frozen=True)
class Sample:
    """A valid full sample: values of the compacted NLP's variables (``values``) and of every
    keyframe variable (``full``), the sequence that produced it, its checked violation."""

    values: Values = field(repr=False)
    full: Values = field(repr=False)
    sequence: tuple[tuple[str, ...], ...]
    max_violation: float
    time_s: float  #: seconds into the run when it was found


@dataclass
class SamplingResult:
    """What a run produced: the samples, every operation, the counters."""

    method: str
    samples: list[Sample]
    operations: list[Operation]
    rollouts: int
    wall_s: float
    #: full assignments that failed the independent check (should be 0)
    rejected: int = 0
    #: seconds spent inside the operations (the rest is the policy's overhead)
    compute_s: float = 0.0

    @property
    def samples_per_s(self) -> float:
        return len(self.samples) / self.wall_s if self.wall_s > 0 else 0.0

    def operation_stats(self, structure: AssignmentStructure) -> list[dict]:
        """Per transition: count, success rate, mean time (ms), mean evaluations."""
        acc: dict[tuple[int, int], list[Operation]] = {}
        for op in self.operations:
            acc.setdefault((op.source, op.target), []).append(op)
        out = []
        for (w, t), ops in sorted(acc.items(), key=lambda kv: -len(kv[1])):
            out.append({"transition": f"{structure.describe(w)} -> {structure.describe(t & ~w)}",
                        "count": len(ops), "success": sum(o.success for o in ops) / len(ops),
                        "time_ms": 1e3 * float(np.mean([o.time_s for o in ops])),
                        "evaluations": float(np.mean([o.evaluations for o in ops]))})
        return out


# -- policies ---------------------------------------------------------------------------------

class Policy:
    """Chooses the next assignment state. ``choose(history, options)`` gets the sequence of
    states so far (starting with 0) and the allowed targets; ``update(history, costs, goal)``
    learns from a finished rollout (``costs[i]``: cost of the transition into ``history[i+1]``)."""

    name = "policy"
    #: chooses among the pruned transitions only (a fixed order may step outside them)
    follows_graph = True

    def reset(self, graph: TransitionGraph, rng: np.random.Generator) -> None:
        self.graph = graph
        self.rng = rng

    def choose(self, history: tuple[int, ...], options: Sequence[int]) -> int:
        raise NotImplementedError

    def update(self, history: tuple[int, ...], costs: Sequence[float], goal: bool) -> None:
        pass


class RandomPolicy(Policy):
    """*Rand*: a uniform choice among the pruned transitions, no learning."""

    name = "rand"

    def choose(self, history, options):
        return int(options[int(self.rng.integers(len(options)))])


class SequencePolicy(Policy):
    """A fixed sampling order: ``groups`` are the sets of variables assigned jointly, in order
    (*Expert 1*: one group with every variable; *Expert 2*: one variable per group)."""

    follows_graph = False

    def __init__(self, groups: Sequence[Sequence[str]], name: str = "sequence"):
        if not groups or any(not g for g in groups):
            raise InputError("a sampling order needs non-empty groups", field="groups", value=groups)
        self.groups = tuple(tuple(g) for g in groups)
        self.name = name

    def reset(self, graph, rng):
        super().reset(graph, rng)
        s = graph.structure
        seen = [k for g in self.groups for k in g]
        if sorted(seen) != sorted(s.keys):
            raise InputError("a sampling order must assign every variable exactly once",
                             field="groups", value=[list(g) for g in self.groups])
        self._states = [0]
        for g in self.groups:
            self._states.append(self._states[-1] | s.mask(g))

    def choose(self, history, options):
        # an order outside the pruned graph is still executed (its operation may fail)
        return self._states[len(history)]


class _Node:
    __slots__ = ("m", "goal", "cost", "children")

    def __init__(self, m: float = 0.0, goal: float = 0.0, cost: float = 0.0):
        self.m = m          #: visits (real rollouts + the warm start's equivalent count)
        self.goal = goal    #: sum of goal indicators of the rollouts through it
        self.cost = cost    #: sum of their costs from this node's transition to the end
        self.children: dict[int, _Node] = {}


class UCTPolicy(Policy):
    """*Tree*: UCT over sequences of assignment states; *Tree-warm* with ``warm_start``
    (each node's ``Q`` from a :class:`WarmStart`, worth ``m_equiv`` visits)."""

    name = "tree"

    def __init__(self, c: float = 1.0, warm_start: "WarmStart | None" = None, m_equiv: float = 5.0):
        if not c >= 0:
            raise InputError("the exploration constant must be non-negative", field="c", value=c)
        if not m_equiv > 0:
            raise InputError("m_equiv must be positive", field="m_equiv", value=m_equiv)
        self.c = float(c)
        self.warm_start = warm_start
        self.m_equiv = float(m_equiv)
        if warm_start is not None:
            self.name = "tree_warm"

    def reset(self, graph, rng):
        super().reset(graph, rng)
        self.root = _Node()
        self.rollouts = 0
        self.goals = 0
        self.total_cost = 0.0
        if self.warm_start is not None:
            self.warm_start.require(graph.structure)
            self._apply(self.warm_start)

    # -- λ and Q ---------------------------------------------------------------------------
    @property
    def c_hat(self) -> float:
        """ĉ: the compute cost per valid sample so far — all cost / samples (all cost before
        the first sample); the warm start's before the first rollout."""
        if self.rollouts:
            return self.total_cost / max(1, self.goals)
        if self.warm_start is not None:
            return self.warm_start.mean_cost
        return 0.0

    @property
    def lam(self) -> float:
        return 1.0 / (self.c_hat + 1.0)

    def q(self, node: _Node) -> float:
        lam = self.lam
        return (1.0 - lam) * node.goal / node.m - lam * node.cost / node.m

    def _node(self, history: tuple[int, ...]) -> _Node:
        n = self.root
        for t in history[1:]:
            n = n.children.setdefault(t, _Node())
        return n

    def choose(self, history, options):
        parent = self._node(history)
        fresh = [t for t in options if t not in parent.children or parent.children[t].m == 0]
        if fresh:  # every child once before the bound applies (m = 0: an infinite bound)
            return int(fresh[int(self.rng.integers(len(fresh)))])
        M = max(parent.m, 1.0)
        scale = self.c * (1.0 - self.lam)
        best, best_v = options[0], -math.inf
        for t in options:  # options are sorted: ties go to the first
            z = parent.children[t]
            v = self.q(z) + scale * math.sqrt(math.log(M) / z.m)
            if v > best_v:
                best, best_v = t, v
        return int(best)

    def update(self, history, costs, goal):
        self.rollouts += 1
        self.goals += int(bool(goal))
        total = float(sum(costs))
        self.total_cost += total
        n = self.root
        n.m += 1
        n.goal += float(goal)
        n.cost += total
        rest = total
        for t, c in zip(history[1:], costs):
            n = n.children.setdefault(t, _Node())
            n.m += 1
            n.goal += float(goal)
            n.cost += rest
            rest -= c

    # -- warm start ------------------------------------------------------------------------
    def export(self, problem_name: str = "") -> "WarmStart":
        """This tree's node values as a :class:`WarmStart` (nodes with a real visit)."""
        s = self.graph.structure
        nodes = []

        def walk(n: _Node, hist: tuple[int, ...]):
            for t, z in sorted(n.children.items()):
                if z.m <= 0:
                    continue
                h = hist + (t,)
                seq, prev = [], 0
                for st in h:
                    seq.append(list(s.keys_of(st & ~prev)))
                    prev = st
                nodes.append({"sequence": seq, "visits": z.m, "goal": z.goal / z.m,
                              "cost": z.cost / z.m})
                walk(z, h)
        walk(self.root, ())
        return WarmStart(s.signature(), nodes, self.c_hat, problems=1,
                         names=(problem_name,) if problem_name else ())

    def _apply(self, ws: "WarmStart") -> None:
        s = self.graph.structure
        m = self.m_equiv
        for nd in ws.nodes:
            state, hist = 0, [0]
            for g in nd["sequence"]:
                state |= s.mask(g)
                hist.append(state)
            z = self._node(tuple(hist))
            z.m, z.goal, z.cost = m, nd["goal"] * m, nd["cost"] * m
        self.root.m = m * max(1, len(self.root.children))


# -- warm start files -------------------------------------------------------------------------

@dataclass(frozen=True)
class WarmStart:
    """Per tree node (a sequence of variable groups), the mean goal indicator and mean cost of
    previous problems of one family; ``mean_cost`` is their ĉ (cost per valid sample). A small versioned JSON file
    (:meth:`save`, :meth:`load`) tied to the structure's signature."""

    signature: str
    nodes: list[dict]
    mean_cost: float
    problems: int = 1
    names: tuple[str, ...] = ()

    def require(self, structure: AssignmentStructure) -> None:
        sig = structure.signature()
        if sig != self.signature:
            raise InputError(f"the warm start was learned on graph {self.signature}, this problem's "
                             f"graph is {sig}", field="signature", value=self.signature)

    @classmethod
    def average(cls, starts: Sequence["WarmStart"]) -> "WarmStart":
        """The average over problems: per node, the mean of the problems' means (nodes missing
        in a problem are averaged over the problems that have them)."""
        if not starts:
            raise InputError("nothing to average", field="starts", value=0)
        sig = starts[0].signature
        for w in starts[1:]:
            if w.signature != sig:
                raise InputError(f"warm starts of different graphs: {sig} and {w.signature}",
                                 field="signature", value=w.signature)
        acc: dict[str, list[dict]] = {}
        order: list[str] = []
        for w in starts:
            for nd in w.nodes:
                key = json.dumps(nd["sequence"])
                if key not in acc:
                    order.append(key)
                acc.setdefault(key, []).append(nd)
        nodes = [{"sequence": json.loads(k),
                  "visits": float(sum(n["visits"] for n in acc[k])),
                  "goal": float(np.mean([n["goal"] for n in acc[k]])),
                  "cost": float(np.mean([n["cost"] for n in acc[k]]))} for k in order]
        return cls(sig, nodes, float(np.mean([w.mean_cost for w in starts])),
                   sum(w.problems for w in starts), tuple(n for w in starts for n in w.names))

    def to_dict(self) -> dict:
        return {"format": WARM_START_FORMAT, "version": WARM_START_VERSION,
                "signature": self.signature, "mean_cost": self.mean_cost,
                "problems": self.problems, "names": list(self.names), "nodes": self.nodes}

    def save(self, path: str | os.PathLike) -> Path:
        """Write atomically (temporary file + rename): a reader never sees half a file."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=".warmstart-", suffix=".json")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(json.dumps(self.to_dict(), indent=1) + "\n")
            os.replace(tmp, p)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
        return p

    @classmethod
    def load(cls, path: str | os.PathLike, structure: AssignmentStructure | None = None) -> "WarmStart":
        """Read a file written by :meth:`save`; with ``structure``, refuse one learned on another
        graph (:class:`InputError` naming both signatures)."""
        p = Path(path)
        try:
            doc = json.loads(p.read_text())
        except FileNotFoundError:
            raise InputError("warm-start file not found", source=str(p)) from None
        except (OSError, json.JSONDecodeError) as e:
            raise InputError(f"not a JSON file: {e}", source=str(p)) from None
        if not isinstance(doc, dict) or doc.get("format") != WARM_START_FORMAT:
            raise InputError(f"not a warm-start file (format must be {WARM_START_FORMAT!r})",
                             source=str(p), field="format",
                             value=doc.get("format") if isinstance(doc, dict) else None)
        if doc.get("version") != WARM_START_VERSION:
            raise InputError(f"unsupported warm-start version (this library reads "
                             f"{WARM_START_VERSION})", source=str(p), field="version",
                             value=doc.get("version"))
        try:
            nodes = [{"sequence": [list(map(str, g)) for g in n["sequence"]],
                      "visits": float(n["visits"]), "goal": float(n["goal"]),
                      "cost": float(n["cost"])} for n in doc["nodes"]]
            ws = cls(str(doc["signature"]), nodes, float(doc["mean_cost"]),
                     int(doc.get("problems", 1)), tuple(doc.get("names", ())))
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"malformed warm-start file: {e!r}", source=str(p)) from None
        if structure is not None:
            try:
                ws.require(structure)
            except InputError as e:
                raise InputError(e.message, source=str(p), field="signature", value=ws.signature) from None
        return ws


# -- the fixed orders ---------------------------------------------------------------------------

_KIND_ORDER = {"object_pose": 0, "relative_pose": 0, "robot_conf": 2}


def one_by_one_order(graph: TransitionGraph) -> list[str]:
    """*Expert 2*'s order: one variable at a time along kept single-variable transitions,
    object and relative poses before robot configurations (the thesis' Expert 2 samples
    ``p, t_q, t_w`` first, then the configurations), ties by key order. InputError if no
    one-by-one sequence survives the pruning."""
    s = graph.structure
    pri = sorted(range(s.n), key=lambda i: (_KIND_ORDER.get(s.variables[i].kind, 1), i))

    def dfs(state: int, order: list[int]) -> list[int] | None:
        if state == s.full:
            return order
        for i in pri:
            t = state | (1 << i)
            if t != state and (state, t) in graph:
                got = dfs(t, order + [i])
                if got is not None:
                    return got
        return None
    got = dfs(0, [])
    if got is None:
        raise InputError("no one-by-one order survives the pruning", field="structure",
                         value=s.name)
    return [s.keys[i] for i in got]


def keyframe_order(problem: SamplingProblem) -> list[list[str]]:
    """*Expert 3*'s groups: the variables of one keyframe jointly, keyframe after keyframe (the
    thesis' Expert 3, "sequential keyframes": Handover ``(q_1, t_q), (q_2, p, w_2, t_w), (w_3)``).
    A variable's keyframe is the first keyframe of the variables merged into it (a grasp held
    from keyframe 1 to 2 belongs to keyframe 1); within a group, the structure's key order.
    InputError if a variable has no keyframe (an NLP that is not a keyframe NLP)."""
    s = problem.structure
    first: dict[str, int] = {}
    for var in problem.original.variables:
        rep = problem.compacted.rep.get(var.key, var.key)
        if rep in s.index and var.time is not None:
            first[rep] = min(first.get(rep, var.time), var.time)
    missing = [k for k in s.keys if k not in first]
    if missing:
        raise InputError("sequential keyframes need every variable's keyframe (Variable.time)",
                         field="variables", value=missing)
    groups: dict[int, list[str]] = {}
    for k in s.keys:
        groups.setdefault(first[k], []).append(k)
    return [groups[t] for t in sorted(groups)]


def expert_keyframes(problem: SamplingProblem) -> SequencePolicy:
    """*Expert 3*: the variables of each keyframe jointly, in keyframe order
    (:func:`keyframe_order`)."""
    return SequencePolicy(keyframe_order(problem), name="expert3")


def expert_joint(structure: AssignmentStructure) -> SequencePolicy:
    """*Expert 1*: every variable jointly, from a random start, every time."""
    return SequencePolicy([structure.keys], name="expert1")


def expert_one_by_one(graph: TransitionGraph, order: Sequence[str] | None = None) -> SequencePolicy:
    """*Expert 2*: one variable at a time, in ``order`` (default :func:`one_by_one_order`)."""
    order = list(order) if order is not None else one_by_one_order(graph)
    return SequencePolicy([[k] for k in order], name="expert2")


# -- the algorithm --------------------------------------------------------------------------------

def generate_solutions(problem: SamplingProblem, policy: Policy | None = None,
                       config: GenerateConfig | None = None, seed: int = 0,
                       progress: Progress | None = None,
                       graph: TransitionGraph | None = None) -> SamplingResult:
    """As many valid full samples as the budget allows (thesis Algorithm "generate
    solutions"). ``policy`` defaults to :class:`UCTPolicy`; ``progress`` gets a dict after every
    rollout (``rollouts``, ``samples``, ``elapsed_s``, ``method``)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError("the seed must be a non-negative integer", field="seed", value=seed)
    cfg = config or GenerateConfig()
    policy = policy or UCTPolicy()
    graph = graph or problem.structure.transition_graph(cfg.pruning)
    if graph.structure.signature() != problem.structure.signature():
        raise InputError("the transition graph belongs to another problem", field="graph",
                         value=graph.structure.name)
    s = problem.structure
    rng_policy = np.random.default_rng([int(seed), 1])
    rng_ops = np.random.default_rng([int(seed), 2])
    policy.reset(graph, rng_policy)
    sampler = ConditionalSampler(problem, cfg.sampler)
    tol = cfg.sampler.nlp.tol
    t0 = time.perf_counter()
    deadline = t0 + cfg.budget_s
    samples: list[Sample] = []
    ops: list[Operation] = []
    rollouts = rejected = 0
    compute = 0.0
    while time.perf_counter() < deadline:
        if cfg.max_rollouts is not None and rollouts >= cfg.max_rollouts:
            break
        if cfg.max_samples is not None and len(samples) >= cfg.max_samples:
            break
        history: tuple[int, ...] = (0,)
        values = Values()
        costs: list[float] = []
        state, ok = 0, True
        while state != s.full:
            options = graph.successors.get(state, ())
            if not options and policy.follows_graph:
                ok = False
                break
            target = policy.choose(history, options)
            op = sampler.run(state, target, values, rng_ops)
            ops.append(op)
            compute += op.time_s
            costs.append(cfg.operation_cost(op))
            if not op.success:
                ok = False
                break
            values.update(op.values)
            state = target
            history = history + (target,)
        goal = ok and state == s.full
        if goal:
            chk = problem.check(values, tol)
            if chk.ok:
                prev, seq = 0, []
                for st in history[1:]:
                    seq.append(s.keys_of(st & ~prev))
                    prev = st
                samples.append(Sample(values.copy(), problem.compacted.expand(values), tuple(seq),
                                      chk.max_violation, time.perf_counter() - t0))
            else:
                rejected += 1
                goal = False
        policy.update(history, costs, goal)
        rollouts += 1
        if progress is not None:
            progress({"method": policy.name, "rollouts": rollouts, "samples": len(samples),
                      "elapsed_s": time.perf_counter() - t0})
    return SamplingResult(policy.name, samples, ops, rollouts, time.perf_counter() - t0,
                          rejected, compute)
