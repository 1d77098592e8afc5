"""The discrete component of a PNTC problem: a SAS+ task over the entities of a :class:`World`.

Variables (thesis, "Factorization of the Discrete State Space"):
``parent_X`` for every movable object X, with values ``X_init`` (its initial location), the
placeable surfaces, the robots and the other blocks; ``robot_R ∈ {free, full}``; and, as in
blocksworld, ``clear_Y ∈ {yes, no}`` for every block that others can be stacked on (so that a
robot only picks the top of a stack and two objects are never placed on one block).

Operators: ``pick X R P`` (from surface/object/initial location P), ``place X R S`` (on a
surface or block S), ``handover X R1 R2``, and for a mobile robot ``start_move R`` /
``end_move R`` (``base_R ∈ {parked, moving}``; it picks, places and hands over only when parked).
Operator names read like the thesis' plans.

Pushing with a held tool (``push_pairs``: pushable object -> sticks): ``parent_X`` also takes the
sticks as values (thesis: "the stick for balls"); ``push_start X R S P`` (R holds S, X rests on
P: a surface or ``X_init`` on a surface; R parked) makes S the parent of X, ``push_end X R S T``
leaves X on a placeable surface T (possibly P). ``tool_S ∈ {idle, busy}`` keeps one push per
stick and forbids placing or handing over a stick while it pushes.

``clear_Y`` is ternary (yes / no / held) so that nothing is placed on a block another robot is
holding unless ``place_on_held``; surfaces with capacity 1 (Hanoi pegs) get a ``clear_S`` too.

Holding a stack (``pick_stacks``; thesis ch. 4, Blocks): ``pick_stack X R P`` picks a block
with others on it, which it carries (their parent stays X, so PNTC's kinematic chains move them
along), and ``place_stack X R S`` puts it down on a surface S (on a block it could land on its
own top, a cycle of parents). ``clear_X`` takes a fourth value ``stack`` (held, something on
it) so that nothing is taken off or put on a carried stack: ``pick`` sets ``held`` from
``yes``, ``pick_stack`` ``stack`` from ``no``, the places map them back (no conditional
effects, so A* on lmcut stays available), and taking Y off a block P asks for ``clear_P = no``
(P not held); the top block of a carried stack is not held itself and may take another block
(the chains carry it). An object that starts on a block Y sits at its initial world pose
(``X_init``), not in Y's frame, until picked; ``moved_X ∈ {no, yes}`` records that first pick,
and Y may be picked with a stack only after it.

Two-ended robots that may climb (``climbers``; :mod:`ftamp.robots.two_ended`): ``anchor_R`` is
what R stands on (``R_init``: its initial world pose; a placeable surface or block) and
``foot_R`` which of its two ends stands there. ``climb R E P S`` (R free) puts the free end E
on S and lets the standing end go: ``anchor_R`` P → S, ``foot_R`` → E. A block stood on has
``clear_S = stood`` (nothing is placed on it, it is not picked), given back when R leaves it.
The free end is the gripper.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from ftamp.errors import InputError, UnknownNameError
from ftamp.pntc.world import World
from ftamp.symbolic import SASTask, validate_plan

__all__ = ["DomainOptions", "Domain", "State"]

State = dict  # var name -> value name (a full or a partial state)


@dataclass(frozen=True)
class DomainOptions:
    actions: tuple[str, ...] = ("pick", "place", "handover")
    stack_on_objects: bool = True        #: blocks may be placed on blocks
    #: objects that can carry others (default: every block)
    supports: tuple[str, ...] | None = None
    #: which robot may pick which object (None: all); a conservative reachability filter
    #: is *not* applied here — infeasibility is the geometry's job.
    pick_robots: Mapping[str, tuple[str, ...]] | None = None
    #: ``allows(action, robot, obj) -> bool``: per-action restrictions from the problem file
    allows: Callable[[str, str, str], bool] | None = None
    #: surfaces/blocks objects may be placed on (None: all)
    place_targets: tuple[str, ...] | None = None
    #: allow placing an object on a block that a robot is holding
    place_on_held: bool = False
    #: a robot may pick a block with others stacked on it, which move with it
    pick_stacks: bool = False
    #: surfaces that hold at most one object directly (capacity 1)
    single_surfaces: tuple[str, ...] = ()
    #: mobile robots whose base moves only between start_move and end_move
    moving_bases: tuple[str, ...] = ()
    #: pushable objects and the sticks that may push them: ((X, (S, ...)), ...)
    push_pairs: tuple[tuple[str, tuple[str, ...]], ...] = ()
    #: two-ended robots that may climb, each with the supports it may stand on (None: every
    #: placeable surface and support block): ((R, (S, ...) | None), ...)
    climbers: tuple[tuple[str, tuple[str, ...] | None], ...] = ()


@dataclass(eq=False)
class Domain:
    world: World
    goal: dict[str, str]
    options: DomainOptions = field(default_factory=DomainOptions)

    def __post_init__(self) -> None:
        w = self.world
        self.robots = list(w.robots)
        self.objects = list(w.objects)
        self.surfaces = [s for s, v in w.surfaces.items() if v.placeable]
        sup = self.options.supports
        if sup is None:
            sup = tuple(o for o in self.objects if w.objects[o].kind == "block") if self.options.stack_on_objects else ()
        for s in sup:
            if s not in w.objects:
                raise UnknownNameError("unknown support object", field="supports", value=s)
        self.supports = list(sup)
        self.push_tools: dict[str, tuple[str, ...]] = {}
        for xo, tools in self.options.push_pairs:
            for n in (xo,) + tuple(tools):
                if n not in w.objects:
                    raise UnknownNameError("unknown object", field="push_pairs", value=n)
            self.push_tools[xo] = tuple(t for t in tools if t != xo)
        self.tools = sorted({t for ts in self.push_tools.values() for t in ts})
        #: climbing robot -> the supports it may stand on (surfaces, then blocks)
        self.climb_targets: dict[str, tuple[str, ...]] = {}
        for r, targets in self.options.climbers:
            ent = w.robots.get(r)
            if ent is None or ent.two_ended is None:
                raise UnknownNameError("not a two-ended robot", field="climbers", value=r)
            allowed = self.surfaces + self.supports
            if targets is not None:
                for t in targets:
                    if t not in allowed:
                        raise UnknownNameError("not a placeable surface or support block",
                                               field="actions.climb.targets", value=t)
                allowed = [t for t in allowed if t in targets]
            self.climb_targets[r] = tuple(allowed)
        self.stood_on = sorted({t for ts in self.climb_targets.values() for t in ts
                                if t in self.supports})
        self.task = self._build_task()

    # -- SAS+ ---------------------------------------------------------------------------------
    def parent_values(self, x: str) -> list[str]:
        vals = [f"{x}_init"] + self.surfaces + self.robots
        vals += [y for y in self.supports if y != x]
        vals += [t for t in self.push_tools.get(x, ()) if t not in vals]
        return vals

    def _build_task(self) -> SASTask:
        w = self.world
        b = SASTask.builder("pntc")
        for x in self.objects:
            b.add_variable(f"parent_{x}", self.parent_values(x))
        for r in self.robots:
            b.add_variable(f"robot_{r}", ["free", "full"])
        stacks = self.options.pick_stacks
        if stacks and self.options.place_on_held:
            raise InputError("pick_stacks cannot be combined with place_on_held",
                             field="pick_stacks", value=True)
        held_vals = [] if self.options.place_on_held else ["held"] + (["stack"] if stacks else [])
        for y in self.supports:
            b.add_variable(f"clear_{y}", ["yes", "no"] + held_vals
                           + (["stood"] if y in self.stood_on else []))
        singles = list(self.options.single_surfaces)
        for sname in singles:
            if sname not in w.surfaces:
                raise UnknownNameError("unknown surface", field="single_surfaces", value=sname)
            b.add_variable(f"clear_{sname}", ["yes", "no"])
        bases = list(self.options.moving_bases)
        for r in bases:
            if r not in w.robots:
                raise UnknownNameError("unknown robot", field="moving_bases", value=r)
            b.add_variable(f"base_{r}", ["parked", "moving"])
        for t in self.tools:
            b.add_variable(f"tool_{t}", ["idle", "busy"])
        for r, targets in self.climb_targets.items():
            b.add_variable(f"anchor_{r}", [f"{r}_init"] + list(targets))
            b.add_variable(f"foot_{r}", list(w.robots[r].ends))
        # holding stacks: an object that starts on a block keeps its initial (world) pose until
        # picked, so that block is picked, with or without a stack, only after it left
        on_block = {}
        if stacks:
            on_block = {x: w.objects[x].init_support for x in self.objects
                        if w.objects[x].init_support in w.objects}
            for x in on_block:
                b.add_variable(f"moved_{x}", ["no", "yes"])
        init = {f"parent_{x}": f"{x}_init" for x in self.objects}
        init.update({f"robot_{r}": "free" for r in self.robots})
        covered = {w.objects[x].init_support for x in self.objects}
        init.update({f"clear_{y}": ("no" if y in covered else "yes") for y in self.supports + singles})
        init.update({f"base_{r}": "parked" for r in bases})
        init.update({f"tool_{t}": "idle" for t in self.tools})
        init.update({f"moved_{x}": "no" for x in on_block})
        init.update({f"anchor_{r}": f"{r}_init" for r in self.climb_targets})
        init.update({f"foot_{r}": w.robots[r].anchor_end for r in self.climb_targets})
        b.set_init(init)
        goal = {}
        for k, v in self.goal.items():
            var = k if k.startswith(("parent_", "robot_", "clear_", "tool_", "anchor_", "foot_")) else f"parent_{k}"
            goal[var] = v
        try:
            b.set_goal(goal)
        except Exception as e:  # the symbolic layer names the bad fact
            raise InputError(f"bad goal: {e}", field="goal", value=self.goal) from None
        acts = set(self.options.actions)
        pick_robots = self.options.pick_robots or {}
        allows = self.options.allows or (lambda a, r, x: True)
        targets = self.options.place_targets
        limited = set(self.supports) | set(singles)

        def parked(*rs):
            return {f"base_{r}": "parked" for r in rs if r in bases}
        for x in self.objects:
            robots_x = pick_robots.get(x, tuple(self.robots))
            clear_x = {f"clear_{x}": "yes"} if x in self.supports else {}
            idle_x = {f"tool_{x}": "idle"} if x in self.tools else {}
            if "pick" in acts:
                for r in (r for r in robots_x if allows("pick", r, x)):
                    for p in [f"{x}_init"] + self.surfaces + [y for y in self.supports if y != x]:
                        pre = {f"parent_{x}": p, f"robot_{r}": "free", **clear_x, **parked(r)}
                        eff = {f"parent_{x}": r, f"robot_{r}": "full"}
                        if clear_x and not self.options.place_on_held:
                            eff[f"clear_{x}"] = "held"
                        if p in limited:
                            eff[f"clear_{p}"] = "yes"
                            if stacks and p in self.supports:
                                pre[f"clear_{p}"] = "no"    # P rests: not a carried stack
                        if p == f"{x}_init" and w.objects[x].init_support in limited:
                            eff[f"clear_{w.objects[x].init_support}"] = "yes"
                        if p == f"{x}_init" and x in on_block:
                            eff[f"moved_{x}"] = "yes"
                        b.add_operator(f"pick {x} {r} {p}", pre=pre, eff=eff)
                        if stacks and clear_x:   # X with the stack on it
                            pre = {**pre, f"clear_{x}": "no",
                                   **{f"moved_{o}": "yes" for o, y in on_block.items() if y == x}}
                            b.add_operator(f"pick_stack {x} {r} {p}", pre=pre,
                                           eff={**eff, f"clear_{x}": "stack"})
            if "place" in acts:
                for r in (r for r in robots_x if allows("place", r, x)):
                    for s in self.surfaces + [y for y in self.supports if y != x]:
                        if targets is not None and s not in targets:
                            continue
                        pre = {f"parent_{x}": r, **parked(r), **idle_x}
                        eff = {f"parent_{x}": s, f"robot_{r}": "free"}
                        if clear_x and not self.options.place_on_held:
                            eff[f"clear_{x}"] = "yes"
                            if stacks:
                                pre[f"clear_{x}"] = "held"
                        if s in limited:
                            pre[f"clear_{s}"] = "yes"
                            eff[f"clear_{s}"] = "no"
                        b.add_operator(f"place {x} {r} {s}", pre=pre, eff=eff)
                        if stacks and clear_x and s in self.surfaces:
                            # a stack goes onto a surface only: on a block it could land on
                            # its own top (X on Y on X), which no SAS+ fact here tells apart
                            b.add_operator(f"place_stack {x} {r} {s}",
                                           pre={**pre, f"clear_{x}": "stack"},
                                           eff={**eff, f"clear_{x}": "no"})
            if "handover" in acts:
                for r1 in robots_x:
                    for r2 in robots_x:
                        if r1 != r2 and allows("handover", r1, x) and allows("handover", r2, x):
                            b.add_operator(f"handover {x} {r1} {r2}",
                                           pre={f"parent_{x}": r1, f"robot_{r2}": "free",
                                                **parked(r1, r2), **idle_x},
                                           eff={f"parent_{x}": r2, f"robot_{r1}": "free",
                                                f"robot_{r2}": "full"})
        if "push" in acts:
            self._push_operators(b, allows, limited, parked)
        self._climb_operators(b)
        for r in bases:
            b.add_operator(f"start_move {r}", pre={f"base_{r}": "parked"}, eff={f"base_{r}": "moving"})
            b.add_operator(f"end_move {r}", pre={f"base_{r}": "moving"}, eff={f"base_{r}": "parked"})
        return b.build()

    def _push_operators(self, b, allows, limited, parked) -> None:
        w = self.world
        for x, tools in self.push_tools.items():
            clear_x = {f"clear_{x}": "yes"} if x in self.supports else {}
            starts = list(self.surfaces)
            if w.objects[x].init_support in w.surfaces:
                starts = [f"{x}_init"] + starts
            for r in (r for r in self.robots if allows("push", r, x)):
                for s in tools:
                    for p in starts:
                        pre = {f"parent_{x}": p, f"parent_{s}": r, f"tool_{s}": "idle",
                               **clear_x, **parked(r)}
                        eff = {f"parent_{x}": s, f"tool_{s}": "busy"}
                        if clear_x and not self.options.place_on_held:
                            eff[f"clear_{x}"] = "held"
                        sup = w.objects[x].init_support if p == f"{x}_init" else p
                        if sup in limited:
                            eff[f"clear_{sup}"] = "yes"
                        b.add_operator(f"push_start {x} {r} {s} {p}", pre=pre, eff=eff)
                    for t in self.surfaces:
                        pre = {f"parent_{x}": s, f"parent_{s}": r, **parked(r)}
                        eff = {f"parent_{x}": t, f"tool_{s}": "idle"}
                        if clear_x and not self.options.place_on_held:
                            eff[f"clear_{x}"] = "yes"
                        if t in limited:
                            pre[f"clear_{t}"] = "yes"
                            eff[f"clear_{t}"] = "no"
                        b.add_operator(f"push_end {x} {r} {s} {t}", pre=pre, eff=eff)

    def _climb_operators(self, b) -> None:
        """``climb R E P S``: free end E of R onto S, R standing on P before (see the module
        docstring)."""
        w = self.world
        for r, targets in self.climb_targets.items():
            ends = w.robots[r].ends
            for e in ends:
                other = ends[1] if e == ends[0] else ends[0]
                for p in [f"{r}_init"] + list(targets):
                    for s in targets:
                        if s == p and s in self.supports:
                            continue     # a block: one foot at a time
                        pre = {f"anchor_{r}": p, f"foot_{r}": other, f"robot_{r}": "free"}
                        eff = {f"anchor_{r}": s, f"foot_{r}": e}
                        if s in self.supports and s != p:
                            pre[f"clear_{s}"] = "yes"
                            eff[f"clear_{s}"] = "stood"
                        if p in self.supports and s != p:
                            pre[f"clear_{p}"] = "stood"
                            eff[f"clear_{p}"] = "yes"
                        b.add_operator(f"climb {r} {e} {p} {s}", pre=pre, eff=eff)

    def anchor(self, r: str, state: State) -> tuple[str, str] | None:
        """(support or ``R_init``, standing end) of robot r in a (partial) state; for a robot
        that never climbs its start; None when the state does not decide it."""
        ent = self.world.robots[r]
        if ent.two_ended is None:
            return None
        if r not in self.climb_targets:
            return f"{r}_init", ent.anchor_end
        a, f = state.get(f"anchor_{r}"), state.get(f"foot_{r}")
        if a is None or f is None:
            return None
        return a, f

    def push_start_support(self, x: str, p: str) -> str | None:
        """The surface X slides on when a push starts from parent value p (None: not a start)."""
        if p == f"{x}_init":
            sup = self.world.objects[x].init_support
            return sup if sup in self.world.surfaces else None
        return p if p in self.world.surfaces else None

    def is_push(self, x: str, parent: str | None) -> bool:
        """Whether parent value ``parent`` of X means 'pushed by that stick'."""
        return parent is not None and parent in self.push_tools.get(x, ())

    # -- states ---------------------------------------------------------------------------------
    def state_dict(self, state: Sequence[int]) -> State:
        t = self.task
        return {v.name: v.values[i] for v, i in zip(t.variables, state)}

    def state_sequence(self, plan: Iterable[str]) -> list[State]:
        """The states s_0..s_K visited by a plan (operator names); raises if it is invalid."""
        plan = list(plan)
        pv = validate_plan(self.task, plan)
        if not pv.valid and pv.failed_step is not None and pv.failed_step < len(plan):
            raise InputError(f"plan is not applicable: {pv.reason}", field="plan",
                             value=plan[pv.failed_step])
        return [self.state_dict(s) for s in pv.states]
