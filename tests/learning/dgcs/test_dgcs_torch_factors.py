"""The torch factors of the DGCS analytic term against the numpy factors (1e-6 on random
inputs), the torch forward kinematics against pinocchio, and SO(3) maps against pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

torch = pytest.importorskip("torch")

from ftamp.learning.dgcs.generators import pick_place_sampling_problem  # noqa: E402
from ftamp.learning.dgcs.scenes import sample_pick_place_scene  # noqa: E402
from ftamp.learning.dgcs.torch_factors import RobotFK, TorchNLP, exp3, log3  # noqa: E402
from ftamp.nlp.factor import EvalContext  # noqa: E402


@pytest.fixture(scope="module")
def problems():
    return [pick_place_sampling_problem(sample_pick_place_scene(np.random.default_rng(s)))
            for s in range(3)]



def _worst_difference(T, problems, rng, trials):
    """The largest |numpy residual - torch residual| over ``trials`` random points of the
    problems in turn (near the start values and far from them), and the factor types seen."""
    worst, seen = 0.0, set()
    for trial in range(trials):
        i = trial % len(problems)
        sp = problems[i]
        scale = (0.1, 1.0, 3.0)[trial % 3]
        vals = {v.key: v.sample(rng) + rng.normal(size=v.dim) * scale for v in sp.nlp.variables}
        x = torch.tensor(np.concatenate([vals[k] for k in T.keys])[None])
        for t, r in zip(T.terms, T.residuals(x, torch.tensor([i]))):
            f = sp.nlp.factors[t.index]
            rn, _ = f.evaluate([vals[k] for k in f.keys], False, EvalContext(False))
            worst = max(worst, float(np.max(np.abs(np.asarray(rn) - r[0].numpy()))))
            seen.add(f.ftype)
    return worst, seen

def test_exp3_log3_match_pinocchio():
    rng = np.random.default_rng(0)
    ws = [rng.normal(size=3) * s for s in (1e-7, 1e-3, 0.5, 2.0, 3.0) for _ in range(4)]
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    ws += [axis * (np.pi - 1e-4), axis * (np.pi - 5e-3), axis * (np.pi - 1e-7), axis * 1e-5]
    W = torch.tensor(np.array(ws))
    R = exp3(W)
    for w, Rt, wt in zip(ws, R, log3(R)):
        assert np.allclose(Rt.numpy(), pin.exp3(w), atol=1e-12)
        assert np.allclose(wt.numpy(), pin.log3(pin.exp3(w)), atol=1e-6)


def test_forward_kinematics_matches_pinocchio(problems):
    sp = problems[0]
    robot = sp.nlp.variable("Q_1")      # the Panda of the scene
    kin = [f for f in sp.nlp.factors if f.ftype == "Kin"][0]
    frame = [e for e in kin.inner.chain_a + kin.inner.chain_b if hasattr(e, "fid")][0]
    fk = RobotFK([frame.robot], frame.fid)
    rng = np.random.default_rng(1)
    q = rng.uniform(robot.lower, robot.upper, size=(20, 7))
    R, p = fk(torch.tensor(q), torch.zeros(20, dtype=torch.long))
    for i in range(20):
        M = frame.robot.frame_pose(q[i], frame.frame)
        assert np.allclose(R[i].numpy(), M.rotation, atol=1e-10)
        assert np.allclose(p[i].numpy(), M.translation, atol=1e-10)


def test_translated_factors_match_numpy_on_random_inputs(problems):
    T = TorchNLP([sp.nlp for sp in problems])
    assert sorted({problems[0].nlp.factors[t.index].ftype for t in T.terms}) == ["Grasp", "Kin", "Pose"]
    assert T.skipped and all("Collision" in s for s in T.skipped)
    worst, _ = _worst_difference(T, problems, np.random.default_rng(2), 60)
    assert worst < 1e-6


def test_violation_feature_is_zero_on_solutions_and_differentiable(problems):
    from ftamp.learning.dgcs.generators import flatten, solve_from

    T = TorchNLP([sp.nlp for sp in problems])
    ok, res = solve_from(problems[1], None, 0)
    assert ok
    x = torch.tensor(flatten(res.values)[None], requires_grad=True)
    v = T.violation_sq(x, torch.tensor([1]))
    assert float(v.detach()) < 1e-6
    # away from the manifold: positive, with a finite gradient that lowers it
    y = (x.detach() + 0.05 * torch.randn_like(x)).requires_grad_(True)
    f = T.violation_sq(y, torch.tensor([1])).sum()
    f.backward()
    assert float(f.detach()) > 1e-4 and torch.isfinite(y.grad).all()
    step = y.detach() - 1e-3 * y.grad / y.grad.norm()
    assert float(T.violation_sq(step, torch.tensor([1]))) < float(f.detach())
    # each structured module sees only its own factors (Pose, Grasp, pick Kin, place Kin)
    names = [T.terms[i].name for i in T.terms_on(("B_2",))]
    assert len(names) == 1 and names[0].startswith("Pose")


def test_assembly_factors_match_numpy_on_random_inputs():
    """Assembly's new factor types, the T joint (RelPose) and the parked bases' PartialEqual,
    and its mobile-base kinematics, against numpy on random inputs."""
    from ftamp.learning.dgcs.generators import assembly_sampling_problem
    from ftamp.learning.dgcs.scenes import sample_assembly_scene

    sps = [assembly_sampling_problem(sample_assembly_scene(np.random.default_rng(s)))
           for s in range(2)]
    T = TorchNLP([sp.nlp for sp in sps])
    types = {sps[0].nlp.factors[t.index].ftype for t in T.terms}
    assert {"RelPose", "PartialEqual", "Kin", "Grasp", "Pose"} <= types
    assert all("Collision" in s for s in T.skipped)
    rng = np.random.default_rng(3)
    worst, seen = _worst_difference(T, sps, rng, 40)
    assert worst < 1e-6 and {"RelPose", "PartialEqual"} <= seen
    # the stem's module sees its placement and the T joint with the bar (its conditioning)
    names = sorted(T.terms[j].name.split("(")[0] for j in T.terms_on(("A_3", "B_4"))
                   if any(o == T.offsets["B_4"] for o, _ in T.terms[j].cols))
    assert names == ["Pose", "RelPose"]
