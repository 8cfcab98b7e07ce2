from __future__ import annotations

from fractions import Fraction
from itertools import product

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.support.models import CAMERA, NBC, reward, threat_space

from trustscout.domain.belief import posterior
from trustscout.domain.decision import decide
from trustscout.domain.learning.grid import GridParameter, problem_for
from trustscout.domain.learning.policy_matching import code_table, precompute
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.types import DomainError

F = Fraction
THREATS = ("none", "armed", "nbc")
PRIOR = {"none": F(3, 5), "armed": F(1, 5), "nbc": F(1, 5)}
# Two binary sensors; the camera's two rates vary on a tiny grid, the NBC sensor is fixed.
BASE = ObservationModel(
    (CAMERA, NBC),
    THREATS,
    {
        "camera": {"armed": {"true": 0.9, "false": 0.1}, "none": {"true": 0.1, "false": 0.9},
                   "nbc": {"true": 0.1, "false": 0.9}},
        "nbc": {"nbc": {"true": 0.9, "false": 0.1}, "none": {"true": 0.1, "false": 0.9},
                "armed": {"true": 0.1, "false": 0.9}},
    },
)
SMALL = (GridParameter("camera", "detect", (F(0), F(1, 2), F(9, 10))),
         GridParameter("camera", "false_alarm", (F(1, 10), F(1, 2))))
COMBOS = [dict(zip(("camera", "nbc"), c, strict=True)) for c in product(("true", "false"), repeat=2)]
KEYS = [f"camera={c['camera']},nbc={c['nbc']}" for c in COMBOS]


def small_table():
    problem = problem_for(BASE, threat_space(), reward(), SMALL)
    return precompute(problem, COMBOS, KEYS)


def brute_code(det: Fraction, fa: Fraction, nbc_det=F(9, 10), nbc_fa=F(1, 10)) -> tuple[int, int]:
    """By hand in Fractions: gear iff P(threat)·6 ≥ 3, i.e. Σ_t δ(t)·prior(t)·L(t) ≥ 0."""
    delta = {"none": F(-3), "armed": F(3), "nbc": F(3)}
    cam = {"armed": det, "none": fa, "nbc": fa}
    nbc = {"nbc": nbc_det, "none": nbc_fa, "armed": nbc_fa}
    code = mask = 0
    for k, c in enumerate(COMBOS):
        lik = {t: (cam[t] if c["camera"] == "true" else 1 - cam[t]) * (nbc[t] if c["nbc"] == "true" else 1 - nbc[t])
               for t in THREATS}
        if sum(PRIOR[t] * lik[t] for t in THREATS) == 0:
            mask |= 1 << k
        elif sum(delta[t] * PRIOR[t] * lik[t] for t in THREATS) >= 0:
            code |= 1 << k
    return code, mask


def test_every_candidate_code_equals_the_brute_force_fraction_code():
    table = small_table()
    assert table.size == 6
    for det, fa in product(SMALL[0].values, SMALL[1].values):
        assert table.code_of(table.index_of((det, fa))) == brute_code(det, fa)


def test_hand_checked_small_grid_matches_agreement_and_ranges():
    table = small_table()
    # Combos in order: (cam T, nbc T), (T, F), (F, T), (F, F).  Worked by hand:
    # detect 0.9, false alarm 0.1: P(threat | cam T, nbc F) = (0.2·0.9·0.9 + 0.2·0.1·0.1)
    #   / (that + 0.6·0.1·0.9) = 0.164/0.218 ≥ 1/2 → gear; nbc T → gear; cam F, nbc F → no gear.
    target = 0b0111
    m = table.query(target)
    members = [(d, f) for d, f in product(SMALL[0].values, SMALL[1].values) if brute_code(d, f) == (target, 0)]
    assert (F(9, 10), F(1, 10)) in members
    assert m.exact and m.count == len(members)
    assert m.contains((F(9, 10), F(1, 10)))
    lo_d, hi_d = min(d for d, _ in members), max(d for d, _ in members)
    lo_f, hi_f = min(f for _, f in members), max(f for _, f in members)
    assert m.ranges == ((lo_d, hi_d), (lo_f, hi_f))
    assert m.agreement() == {n: lo for n, lo, hi in (("camera.detect", lo_d, hi_d), ("camera.false_alarm", lo_f, hi_f)) if lo == hi}
    # Closest to the initial model (detect 0.9, false alarm 0.1) is that model itself.
    assert m.chosen == (F(9, 10), F(1, 10))


def test_combinations_a_candidate_deems_impossible_are_dont_care():
    # detect 0 and false alarm … never 0 here, so no combination is impossible; with the NBC
    # sensor's rates at 0 and 1 the "nbc true under no NBC threat" combination would be.
    code, mask = brute_code(F(0), F(1, 10), nbc_det=F(1), nbc_fa=F(0))
    assert mask == 0b0000  # an NBC threat still makes nbc=true possible
    problem = problem_for(BASE, threat_space({"none": 0.5, "armed": 0.5, "nbc": 0.0}), reward(),
                          (GridParameter("nbc", "false_alarm", (F(0),)),))
    table = precompute(problem, COMBOS, KEYS)
    _, mask = table.code_of(0)
    assert mask == 0b0101  # nbc=true is impossible without an NBC threat: don't care


def test_no_exact_match_reports_the_nearest_groups():
    table = small_table()
    m = table.query(0b1000)  # gear only when neither sensor fires: no model does that
    assert not m.exact and m.disagreements >= 1
    assert m.count >= 1


def test_a_q_from_a_known_grid_model_has_that_model_among_the_matches():
    from tests.support.models import model_2016

    from trustscout.domain.learning.grid import default_parameters
    from trustscout.domain.learning.learner import q_policy
    from trustscout.domain.learning.matcher import target_code
    from trustscout.domain.learning.model_free import initial_q

    params = default_parameters(model_2016().sensors)
    problem = problem_for(model_2016(), threat_space(), reward(), params)
    combos = tuple(tuple(c.items()) for c in model_2016().combinations())
    table = code_table(problem, combos)
    rng = np.random.default_rng(4)
    for _ in range(5):
        values = tuple(F(int(k), 10) for k in rng.integers(0, 11, size=len(params)))
        known = problem.model(values, model_2016().sensors)
        q = initial_q(known, threat_space(), reward())
        m = table.query(target_code(table.combos, q_policy(q)))
        assert m.exact and m.contains(values)
        for (lo, hi), v in zip(m.ranges, values, strict=True):
            assert lo <= v <= hi


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(SMALL[0].values), st.sampled_from(SMALL[1].values), st.sampled_from(range(4)))
def test_exact_classification_agrees_with_float_decide_away_from_the_threshold(det, fa, k):
    table = small_table()
    code, mask = table.code_of(table.index_of((det, fa)))
    model = BASE.with_table("camera", {t: {"true": float(det if t == "armed" else fa),
                                           "false": float(1 - (det if t == "armed" else fa))} for t in THREATS})
    post = posterior(threat_space().prior, model, COMBOS[k])
    if post.impossible:
        assert mask >> k & 1
        return
    if abs(post.p_threat - 0.5) > 1e-9:
        assert bool(code >> k & 1) == (decide(reward(), post.belief).recommendation == "gear")


def test_a_grid_too_fine_for_64_bit_arithmetic_is_refused():
    odd = tuple(F(1, p) for p in (7919, 7907, 7901))
    problem = problem_for(BASE, threat_space(), reward(),
                          (GridParameter("camera", "detect", odd), GridParameter("nbc", "detect", odd),
                           GridParameter("camera", "false_alarm", odd), GridParameter("nbc", "false_alarm", odd)))
    with pytest.raises(DomainError, match="64-bit"):
        precompute(problem, COMBOS, KEYS)
