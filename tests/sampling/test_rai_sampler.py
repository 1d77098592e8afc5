"""The outside sampler: rai's NLP_Sampler (what optsam re-exports) on the same factored NLP.

Every sample it contributes must pass the full keyframe check, the same seed must repeat the
same samples, and an infeasible NLP is zero samples, not an error. Skipped, with the reason,
where ``robotic`` is not installed.
"""

import numpy as np
import pytest

from conftest import Circle, toy_nlp
from ftamp.errors import InputError
from ftamp.nlp import FactoredNLP, Variable
from ftamp.nlp.peers import available_peers, rai_nlp_sampler
from ftamp.sampling import GenerateConfig, SamplingProblem

WHY = available_peers()["rai"]
pytestmark = pytest.mark.skipif(WHY is not None, reason=str(WHY))

TOL = GenerateConfig().sampler.nlp.tol


def _calls(n):
    return GenerateConfig(budget_s=120.0, max_rollouts=n)


def test_raw_points_lie_in_the_ambient_box_and_are_verified_by_our_assembly():
    from ftamp.nlp.peers.rai_sampler import ambient_box

    nlp = toy_nlp()
    lo, hi = ambient_box(nlp)
    sampler = rai_nlp_sampler(nlp, seed=0)
    for _ in range(5):
        got = sampler.sample()
        for k in nlp.keys:
            assert np.all(got.values[k] >= lo[k] - 1e-12) and np.all(got.values[k] <= hi[k] + 1e-12)
        # the violation is ours, recomputed at the returned point
        x = got.values["a"]
        assert got.max_violation >= abs(x @ x - 1.0) - 1e-12
        assert got.evaluations > 0


def test_unbounded_variables_get_the_box_of_their_initial_region():
    from ftamp.nlp.peers.rai_sampler import ambient_box

    v = Variable("p", 3, init_center=[1.0, 0.0, 0.0], init_scale=[0.1, 0.2, 0.3])
    lo, hi = ambient_box(FactoredNLP([v], []))
    assert np.allclose(lo["p"], [0.9, -0.2, -0.3]) and np.allclose(hi["p"], [1.1, 0.2, 0.3])


def test_projected_samples_pass_the_full_check_and_repeat_with_the_seed(pick_place):
    from ftamp.sampling.peers import RAI_SAMPLER_METHOD, generate_with_rai_sampler

    a = generate_with_rai_sampler(pick_place, _calls(4), seed=0)
    assert a.method == RAI_SAMPLER_METHOD and a.rollouts == 4 and a.rejected == 0
    assert len(a.operations) == 4 and len(a.samples) >= 1
    for smp in a.samples:
        assert pick_place.check(smp.values, TOL).ok  # again, independently of the run
        assert set(smp.full) == set(pick_place.original.keys)
    b = generate_with_rai_sampler(pick_place, _calls(4), seed=0)
    assert len(a.samples) == len(b.samples)
    for x, y in zip(a.samples, b.samples):
        assert all(np.array_equal(x.values[k], y.values[k]) for k in x.values)
    c = generate_with_rai_sampler(pick_place, _calls(4), seed=1)
    assert c.samples
    assert not all(np.array_equal(x.values["Q_1"], y.values["Q_1"])
                   for x, y in zip(a.samples, c.samples))


def test_without_projection_rais_points_are_kept_only_when_they_pass_our_tolerance():
    from ftamp.sampling.peers import generate_with_rai_sampler

    toy = SamplingProblem.from_nlp(toy_nlp(), name="toy")
    res = generate_with_rai_sampler(toy, _calls(6), seed=0, project=False)
    assert res.rollouts == 6
    for smp in res.samples:
        assert toy.check(smp.values, TOL).ok
    assert sum(o.success for o in res.operations) == len(res.samples)


def test_an_infeasible_nlp_gives_zero_samples():
    from ftamp.sampling.peers import generate_with_rai_sampler

    # c on the unit circle inside a box that excludes it: no feasible point
    vs = [Variable("c", 2, lower=-0.5, upper=0.5)]
    bad = SamplingProblem.from_nlp(FactoredNLP(vs, [Circle("c")], name="ring"), name="ring")
    res = generate_with_rai_sampler(bad, _calls(3), seed=0)
    assert res.rollouts == 3 and res.samples == [] and not any(o.success for o in res.operations)


def test_bad_options_and_seeds_are_named():
    with pytest.raises(InputError) as e:
        rai_nlp_sampler(toy_nlp(), options={"noSuchOption": 1})
    assert e.value.field == "options"
    with pytest.raises(InputError) as e:
        rai_nlp_sampler(toy_nlp(), seed=-1)
    assert e.value.field == "seed"
