"""Reference: the pick-and-place keyframes solved natively by rai's KOMO.

What a user would otherwise write: rai's own ``pandaSingle.g`` (one Panda on a table), a block
0.06 × 0.15 × 0.09 m on the table, ``KOMO(C, phases=2, slicesPerPhase=1, kOrder=1,
enableCollisions=True)`` — two keyframes, like our ``pick_place`` problem — with

* accumulated collisions = 0 and joint limits ≤ 0 at all keyframes, a velocity control cost;
* keyframe 1: mode switch ``stable`` (gripper holds the block), top grasp: ``positionDiff``
  (gripper – block) = 0 up to 0.02 m below the top, gripper z = world z (KOMO's gripper z points
  back up its approach), gripper x ⟂ block y;
* keyframe 2: mode switch ``stable`` onto the table, block centre at the target spot
  (``positionDiff`` block – target on x, y), block resting on the table (``aboveBox``-style
  height equality through ``positionDiff`` on z) and upright.

KOMO's model differs from ours (its own collision meshes and frames, quaternion joints of the
block), so times compare the *tools*, not the same NLP. ``KOMO.initWithWaypoints`` segfaults in
robotic 0.4.2 and is not used: seed 0 is KOMO's default initialisation (the current
configuration), seeds ≥ 1 use ``initRandom`` after ``ry.rnd_seed(seed)``.

Run: ``python -m bench.nlp.komo_pick_place [--seeds 20]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def build_komo(ry):
    C = ry.Config()
    C.addFile(ry.raiPath("scenarios/pandaSingle.g"))
    C.addFrame("box", "table").setJoint(ry.JT.rigid).setShape(ry.ST.ssBox, [0.06, 0.15, 0.09, 0.005]) \
        .setRelativePosition([-0.25, 0.1, 0.1]).setContact(1).setMass(0.1)
    C.addFrame("target", "table").setShape(ry.ST.marker, [0.1]).setRelativePosition([0.25, 0.15, 0.1])
    komo = ry.KOMO(C, 2, 1, 1, True)
    komo.addControlObjective([], 1, 1e-1)
    komo.addObjective([], ry.FS.accumulatedCollisions, [], ry.OT.eq)
    komo.addObjective([], ry.FS.jointLimits, [], ry.OT.ineq)
    komo.addModeSwitch([1.0, 2.0], ry.SY.stable, ["l_gripper", "box"], True)
    komo.addObjective([1.0], ry.FS.positionDiff, ["l_gripper", "box"], ry.OT.eq, [1e1], [0, 0, 0.025])
    komo.addObjective([1.0], ry.FS.vectorZ, ["l_gripper"], ry.OT.eq, [1e1], [0, 0, 1])
    komo.addObjective([1.0], ry.FS.scalarProductXY, ["l_gripper", "box"], ry.OT.eq, [1e1], [0])
    komo.addModeSwitch([2.0, -1.0], ry.SY.stable, ["table", "box"], False)
    komo.addObjective([2.0], ry.FS.positionDiff, ["box", "target"], ry.OT.eq, [1e1])
    komo.addObjective([2.0], ry.FS.vectorZ, ["box"], ry.OT.eq, [1e1], [0, 0, 1])
    return C, komo


def run_komo(seeds: int = 20, tol: float = 1e-4) -> dict:
    """Solve the KOMO pick-and-place ``seeds`` times; success = rai's own ``feasible`` flag
    (KOMO's NLP is not ours to verify; rai's eq/ineq sums are recorded)."""
    import robotic as ry

    times, solve_times, ok, sums, n = [], [], [], [], 0
    for seed in range(seeds):
        t0 = time.perf_counter()
        C, komo = build_komo(ry)
        if seed > 0:
            ry.rnd_seed(seed)
            komo.initRandom()
        s = ry.NLP_Solver()
        s.setProblem(komo.nlp())
        s.setOptions(verbose=0, stopTolerance=tol)
        s.setSolver(ry.OptMethod.AugmentedLag)  # after setOptions (it resets the method)
        t1 = time.perf_counter()
        ret = s.solve()
        t2 = time.perf_counter()
        times.append(t2 - t0)
        solve_times.append(t2 - t1)
        n = len(np.asarray(ret.x).reshape(-1))
        ok.append(bool(ret.feasible))
        sums.append((float(ret.eq), float(ret.ineq)))
        del komo, C
    ts = np.array(times)
    good = ts[np.array(ok, bool)]
    return {"runs": seeds, "success": int(sum(ok)), "n": n,
            "median_time_s": float(np.median(ts)),
            "median_time_success_s": float(np.median(good)) if good.size else float("nan"),
            "median_solve_time_s": float(np.median(solve_times)),
            "times_s": times, "solve_times_s": solve_times, "ok": ok, "eq_ineq_sums": sums,
            "note": "time includes building Config+KOMO; success = rai's feasible flag"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.nlp.komo_pick_place")
    ap.add_argument("--seeds", type=int, default=20)
    a = ap.parse_args(argv)
    r = run_komo(a.seeds)
    print(f"KOMO pick-and-place: {r['success']}/{r['runs']} solved, n={r['n']}, median "
          f"{r['median_time_s'] * 1e3:.1f} ms (successes {r['median_time_success_s'] * 1e3:.1f} ms; "
          f"NLP_Solver.solve alone {r['median_solve_time_s'] * 1e3:.1f} ms)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
