"""Small SAS+ tasks for tests and benchmarks (no geometry).

* :func:`stacking_task` -- robots picking, placing, handing over and stacking objects, in the
  variable style of the thesis (``parent_B`` in ``[B_init, table, Q, W, A]``, ``robot_Q`` in
  ``[free, full]``); several operators share discrete effects but have distinct names (e.g.
  ``place B Q table_0`` / ``place B Q table_1``, two table regions with the same symbolic effect).
* :func:`random_task` -- seeded random tasks with 2-3 variables, optional conditional effects.
"""

from __future__ import annotations

import random

from ftamp.symbolic.sas import Effect, Operator, SASTask, Variable

__all__ = ["stacking_task", "random_task"]


def stacking_task(n_objects: int = 2, robots: tuple[str, ...] = ("Q", "W"),
                  table_regions: int = 1, goal_tower: bool = True) -> SASTask:
    """Objects ``A, B, ...`` start at their own ``<X>_init`` places; the goal stacks them into a
    tower on the table (``A`` at the bottom) when ``goal_tower``, else puts them all on the table.

    Variables: ``parent_X`` (``X_init``, ``table``, each robot, each other object),
    ``clear_X`` (``clear``, ``covered``), ``robot_R`` (``free``, ``full``).
    Operators: ``pick X R P``, ``place X R P`` (P a table region ``table_<i>`` -- all mapping to
    the value ``table`` -- or another object) and ``handover X R1 R2``.
    """
    objs = [chr(ord("A") + i) for i in range(n_objects)]
    b = SASTask.builder(f"stacking_{n_objects}x{len(robots)}")
    for o in objs:
        b.add_variable(f"parent_{o}", [f"{o}_init", "table", *robots, *(x for x in objs if x != o)])
        b.add_variable(f"clear_{o}", ["clear", "covered"])
    for r in robots:
        b.add_variable(f"robot_{r}", ["free", "full"])
    b.set_init({**{f"parent_{o}": f"{o}_init" for o in objs},
                **{f"clear_{o}": "clear" for o in objs}, **{f"robot_{r}": "free" for r in robots}})
    if goal_tower:
        goal = {f"parent_{objs[0]}": "table"}
        goal.update({f"parent_{o}": objs[i] for i, o in enumerate(objs[1:])})
    else:
        goal = {f"parent_{o}": "table" for o in objs}
    b.set_goal(goal)
    regions = [f"table_{i}" for i in range(table_regions)]
    for o in objs:
        others = [x for x in objs if x != o]
        for r in robots:
            free_r = {f"robot_{r}": "free"}
            for src in [f"{o}_init", "table", *others]:
                eff = {f"parent_{o}": r, f"robot_{r}": "full"}
                if src in others:
                    eff[f"clear_{src}"] = "clear"
                b.add_operator(f"pick {o} {r} {src}",
                               pre={f"parent_{o}": src, f"clear_{o}": "clear", **free_r}, eff=eff)
            for dst in [*regions, *others]:
                pre = {f"parent_{o}": r}
                eff = {f"parent_{o}": "table" if dst in regions else dst, f"robot_{r}": "free"}
                if dst in others:
                    pre[f"clear_{dst}"] = "clear"
                    eff[f"clear_{dst}"] = "covered"
                b.add_operator(f"place {o} {r} {dst}", pre=pre, eff=eff)
            for r2 in robots:
                if r2 != r:
                    b.add_operator(f"handover {o} {r} {r2}",
                                   pre={f"parent_{o}": r, f"robot_{r2}": "free"},
                                   eff={f"parent_{o}": r2, f"robot_{r}": "free",
                                        f"robot_{r2}": "full"})
    return b.build()


def random_task(seed: int, n_vars: tuple[int, int] = (2, 3), domain: tuple[int, int] = (2, 3),
                n_ops: tuple[int, int] = (3, 5), conditional: bool = True) -> SASTask:
    """A seeded random task. Each operator has at most one effect per variable (so effects never
    conflict); with ``conditional`` some effects get a one-fact condition."""
    rng = random.Random(seed)
    nv = rng.randint(*n_vars)
    variables = tuple(Variable(f"x{i}", tuple(f"v{j}" for j in range(rng.randint(*domain))))
                      for i in range(nv))
    sizes = [len(v.values) for v in variables]
    ops = []
    for k in range(rng.randint(*n_ops)):
        pre_vars = rng.sample(range(nv), rng.randint(0, min(2, nv)))
        pre = tuple((v, rng.randrange(sizes[v])) for v in sorted(pre_vars))
        eff_vars = rng.sample(range(nv), rng.randint(1, min(2, nv)))
        effects = []
        for v in sorted(eff_vars):
            cond = ()
            if conditional and rng.random() < 0.3:
                cv = rng.randrange(nv)
                cond = ((cv, rng.randrange(sizes[cv])),)
            effects.append(Effect(v, rng.randrange(sizes[v]), cond))
        ops.append(Operator(f"op{k}", pre, tuple(effects), rng.choice([1, 1, 2])))
    init = tuple(rng.randrange(s) for s in sizes)
    goal_vars = rng.sample(range(nv), rng.randint(1, min(2, nv)))
    goal = tuple((v, rng.randrange(sizes[v])) for v in sorted(goal_vars))
    return SASTask(variables, tuple(ops), init, goal, f"random_{seed}")
