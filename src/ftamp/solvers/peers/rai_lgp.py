"""``rai_lgp``: rai's LGP solver (package ``robotic``) on our problems, checked by our validator.

The problem is exported (:mod:`ftamp.solvers.peers.rai_export`) and solved by
:mod:`ftamp.solvers.peers._rai_worker` in a subprocess under a hard wall-clock limit (the time
left of the run) and a memory limit (``memory_mb``): rai's ``LGP_Tool.solve`` has no time
limit of its own, so the process group is killed at the deadline, leaving no process behind.
rai's plan becomes our PNTC plan, its full motion (keyframes at the ends of its phases, its
30 steps per phase as waypoints) a :class:`~ftamp.solution.Solution`, which goes through the
same validator as every other solver's. The run counts as solved only when the validator
accepts the motion; a motion rai returns that the validator rejects is status ``no_plan`` with
the violations in the message, and the motion kept in the solution (to look at). rai's own
verdict is in ``stats["rai_feasible"]``.
"""

from __future__ import annotations

import json
import os
import sys
from collections import Counter
from dataclasses import dataclass

import numpy as np

from ftamp.errors import InputError
from ftamp.solution import Solution, SolveStatus, matrix_to_pose7, pose7_to_matrix
from ftamp.solvers.context import RunContext, Solver
from ftamp.solvers.options import SolverOptions
from ftamp.solvers.peers.rai_export import (GEOMETRIES, PICKS, Unsupported, export_domain,
                                            rai_plan_to_ours)

__all__ = ["RaiLGP", "RaiLGPOptions", "motion_to_solution"]

_WORKER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "_rai_worker.py")


@dataclass(frozen=True)
class RaiLGPOptions(SolverOptions):
    """Options of the rai peer."""

    #: memory limit of rai's process [MiB] (its address space; its search took 3.8 GB on packed_5)
    memory_mb: int = 4096
    #: robot collision geometry given to rai: bodies (our capsules and rounded boxes, which
    #: contain the URDF meshes) or meshes (the URDF collision meshes)
    geometry: str = "bodies"
    #: rai's pick: touch (its gripper point on the object, any shape) or box (its box grasp,
    #: the fingers across the object's y axis: only for objects at most 8 cm along y)
    pick: str = "touch"

    def check(self) -> None:
        if self.pick not in PICKS:
            raise InputError(f"pick must be one of {list(PICKS)}", field="options.pick",
                             value=self.pick)
        if self.memory_mb < 16:
            raise InputError("memory_mb must be at least 16", field="options.memory_mb",
                             value=self.memory_mb)
        if self.geometry not in GEOMETRIES:
            raise InputError(f"geometry must be one of {list(GEOMETRIES)}",
                             field="options.geometry", value=self.geometry)


def _events(stdout: str) -> dict[str, dict]:
    out = {}
    for line in stdout.splitlines():
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            d = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(d, dict) and "event" in d:
            out[d["event"]] = d
    return out


def _out_of_memory(out) -> bool:
    """Whether rai's process died of its address-space limit: an allocation that failed (rai's
    ``resizeMEM`` / ``bad_alloc``), then an abort or a segfault."""
    err = out.stderr[-4000:]
    return (out.returncode is not None and out.returncode != 0
            and ("resizeMEM" in err or "bad_alloc" in err or "MemoryError" in err))


def motion_to_solution(domain, plan: list[str], motion: dict, *, problem: str, solver: str,
                       seed: int) -> Solution:
    """Our Solution of rai's full motion: keyframe k (k ≥ 1) is the last step of rai's phase
    k, keyframe 0 the initial state; the waypoints of phase k are keyframe k−1 followed by
    the phase's steps; object world poses from rai's frames (its shape frame turned back into
    our object frame)."""
    w = domain.world
    S = int(motion["steps_per_phase"])
    K = len(plan)
    path = np.asarray(motion["path"], dtype=float)
    poses = np.asarray(motion["poses"], dtype=float)
    q0 = np.asarray(motion["q0"], dtype=float)
    if path.shape[0] < K * S:
        raise InputError("rai's motion is shorter than its plan", field="motion.path",
                         value=f"{path.shape[0]} steps for {K} phases of {S}")
    col = {j: i for i, j in enumerate(motion["joints"])}
    fidx = {f: i for i, f in enumerate(motion["frames"])}
    from ftamp.solvers.peers.rai_export import robot_frame

    def q_of(row: np.ndarray, r: str) -> list[float]:
        m = w.robots[r].model.model
        return [float(row[col[robot_frame(r, m.names[j])]]) for j in range(1, m.njoints)]

    def objects_at(t: int | None) -> dict[str, list[float]]:
        out = {}
        for x, o in w.objects.items():
            if t is None:
                out[x] = matrix_to_pose7(o.init_pose)
                continue
            T = pose7_to_matrix(poses[t, fidx[x]])
            if o.shape_offset is not None:
                T = T @ np.linalg.inv(np.asarray(o.shape_offset, dtype=float))
            out[x] = matrix_to_pose7(T)
        return out

    rows = [q0] + [path[k * S - 1] for k in range(1, K + 1)]
    keyframes = [{"robots": {r: q_of(rows[0], r) for r in w.robots}, "objects": objects_at(None)}]
    keyframes += [{"robots": {r: q_of(rows[k], r) for r in w.robots},
                   "objects": objects_at(k * S - 1)} for k in range(1, K + 1)]
    trajectories = []
    for k in range(1, K + 1):
        steps = [rows[k - 1]] + [path[t] for t in range((k - 1) * S, k * S)]
        trajectories.append({r: [q_of(s, r) for s in steps] for r in w.robots})
    states = [dict(s) for s in domain.state_sequence(plan)]
    return Solution(problem=problem, solver=solver, seed=seed, status=SolveStatus.SOLVED,
                    plan=list(plan), states=states, keyframes=keyframes,
                    trajectories=trajectories)


class RaiLGP(Solver):
    """rai's LGP solver in a subprocess; its motion validated by ours."""

    name = "rai_lgp"
    description = ("peer: rai's LGP solver (robotic) on the exported problem, in a subprocess "
                   "with a hard time and memory limit; its motion checked by our validator")
    default_options = RaiLGPOptions()

    def _solve(self, domain, ctx: RunContext) -> Solution:
        from ftamp.symbolic._process import run_process, scratch_dir
        from ftamp.validate import validate_solution

        opts: RaiLGPOptions = ctx.options
        export = export_domain(domain, geometry=opts.geometry, pick=opts.pick)  # Unsupported: bad input
        with scratch_dir("ftamp_rai_") as tmp:
            export.write(tmp)
            req = json.dumps({"folder": str(tmp), "seed": ctx.seed})
            env = dict(os.environ)
            env.setdefault("OPENBLAS_NUM_THREADS", "1")
            ctx.report("rai", stage="start")
            # the worker as a script: it imports rai and numpy only, not this package
            out = run_process([sys.executable, "-I", _WORKER],
                              stdin_text=req, cwd=tmp, timeout_s=max(0.1, ctx.deadline.remaining),
                              memory_limit_mb=opts.memory_mb, env=env)
        ev = _events(out.stdout)
        st = ctx.stats
        extra = {"rai_time_s": out.time_s, "rai_cpu_s": out.cpu_s,
                 "rai_collision_pairs": len(export.pairs),
                 "rai_maxrss_mb": ev.get("done", {}).get("maxrss_mb")}
        if "plan" in ev:
            extra["rai_plan_time_s"] = ev["plan"]["time_s"]
            extra["rai_decisions"] = ev["plan"]["decisions"]
        if "motion" in ev:
            m = ev["motion"]
            extra.update(rai_feasible=m["feasible"], rai_eq=m["eq"], rai_ineq=m["ineq"],
                         rai_motion_time_s=m["time_s"])
        ctx.add_stats(lambda: extra)
        if "plan" not in ev:
            if out.timed_out:
                return ctx.finish(SolveStatus.TIMEOUT, "rai's LGP search returned no plan "
                                  "within the time limit (its process was killed)")
            if _out_of_memory(out):
                return ctx.finish(SolveStatus.ERROR, f"rai ran out of its memory limit "
                                  f"({opts.memory_mb} MiB, option memory_mb) without a plan")
            return ctx.finish(SolveStatus.ERROR, f"rai's process ended ({out.returncode}) "
                              f"without a plan: {out.stderr.strip()[-400:]}")
        decisions = ev["plan"]["decisions"]
        if not decisions:
            return ctx.finish(SolveStatus.NO_PLAN, "rai's LGP search returned an empty plan")
        try:
            plan = rai_plan_to_ours(domain, decisions, export.grippers)
        except InputError as exc:       # rai's answer, not the user's input
            return ctx.finish(SolveStatus.ERROR, f"rai's plan cannot be read: {exc}")
        st.plans_tried += 1
        ctx.report("plan", plan=plan)
        if "motion" not in ev:
            status = SolveStatus.TIMEOUT if out.timed_out else SolveStatus.ERROR
            why = ("within the time limit" if out.timed_out else
                   f"within its memory limit ({opts.memory_mb} MiB)" if _out_of_memory(out)
                   else f"(process ended {out.returncode})")
            return ctx.finish(status, "rai found a plan but no full motion " + why, plan=plan)
        m = ev["motion"]
        try:
            sol = motion_to_solution(domain, plan, m, problem=ctx.problem, solver=ctx.solver,
                                     seed=ctx.seed)
        except InputError as exc:
            return ctx.finish(SolveStatus.NO_PLAN, f"rai's plan does not apply here: {exc}",
                              plan=plan)
        rep = validate_solution(domain, sol, workers=ctx.config.workers)
        st.trajectory_validation_time += rep.time_s
        extra["validator_violations"] = dict(Counter(v.kind for v in rep.violations))
        extra["validated"] = bool(rep.ok)
        if rep.ok:
            return ctx.finish(SolveStatus.SOLVED, plan=plan, motion=sol)
        st.trajectory_rejected += 1
        kinds = ", ".join(f"{k} ×{n}" for k, n in sorted(extra["validator_violations"].items()))
        return ctx.finish(SolveStatus.NO_PLAN,
                          f"rai returned a motion (its own verdict: "
                          f"{'feasible' if m['feasible'] else 'infeasible'}) that the validator "
                          f"rejects: {kinds}; first: {rep.violations[0]}", plan=plan, motion=sol)


__all__ += ["Unsupported"]
