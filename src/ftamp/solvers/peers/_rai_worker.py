"""The subprocess that runs rai's LGP solver on an exported problem (run as a script: it imports
numpy and rai only, nothing of ftamp).

Reads one JSON request on stdin — ``{"folder": <the export>, "seed": n}`` — and writes JSON
lines on stdout, each as soon as it is known (a run killed by the time or memory limit still
leaves what it had found):

* ``{"event": "plan", "decisions": [[...], ...], "time_s": t}`` — rai's LGP search result
  (``LGP_Tool.solve``: its skeleton search with keyframe NLPs);
* ``{"event": "motion", "feasible": b, "eq": e, "ineq": g, "steps_per_phase": S,
  "joints": [...], "path": T×n, "frames": [...], "poses": T×F×7, "time_s": t}`` — the full
  motion problem of that plan (``get_fullMotionProblem(True)``, warm-started from the
  keyframes) solved with ``NLP_Solver``; ``feasible`` is rai's own verdict;
* ``{"event": "done", "maxrss_mb": m}``.

rai prints its logs on stdout too; the parent reads only the lines that parse as JSON objects
with an ``event``. Only this module and :mod:`ftamp.solvers.peers.rai_lgp`'s checks import
``robotic``.
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time


def _emit(out, **kw) -> None:
    out.write(json.dumps(kw) + "\n")
    out.flush()


def main() -> int:
    req = json.loads(sys.stdin.read())
    # rai writes its logs to file descriptor 1; keep our JSON on a private copy of it and send
    # rai's output to stderr
    out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    import numpy as np
    import robotic as ry

    folder = req["folder"]
    os.chdir(folder)
    ry.rnd_seed(int(req.get("seed", 0)))
    t0 = time.perf_counter()
    C = ry.Config()
    C.addFile(os.path.join(folder, "scene.g"))
    tamp = ry.default_LGP_TAMP_Abstraction(C, os.path.join(folder, "problem.lgp"))
    lgp = ry.LGP_Tool(C, tamp)
    lgp.solve(0)
    decisions = [[str(s) for s in d] for d in lgp.getSolvedPlan()]
    _emit(out, event="plan", decisions=decisions, time_s=time.perf_counter() - t0)
    if decisions:
        komo = lgp.get_fullMotionProblem(True)
        ret = ry.NLP_Solver(komo.nlp(), verbose=0).solve()
        joints = list(C.getJointNames())
        frames = list(C.getFrameNames())
        path = np.asarray(komo.getPath(), dtype=float)
        poses = np.asarray(komo.getPathFrames(), dtype=float)[:, :len(frames), :]
        _emit(out, event="motion", feasible=bool(ret.feasible), eq=float(ret.eq),
              ineq=float(ret.ineq), steps_per_phase=int(komo.getT() // max(1, len(decisions))),
              joints=joints, path=path.tolist(), frames=frames, poses=poses.tolist(),
              q0=np.asarray(C.getJointState(), dtype=float).tolist(),
              time_s=time.perf_counter() - t0)
    _emit(out, event="done",
          maxrss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
    return 0


if __name__ == "__main__":
    sys.exit(main())
