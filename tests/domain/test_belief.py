from __future__ import annotations

from fractions import Fraction
from itertools import product

from hypothesis import given
from hypothesis import strategies as st
from tests.support.models import SENSORS, THREATS, models, priors, readings

from trustscout.domain.belief import posterior
from trustscout.domain.sensors import ObservationModel, Sensor


@given(priors(), models(detecting=False), readings())
def test_belief_is_a_distribution(prior, model, obs):
    post = posterior(prior, model, obs)
    assert abs(sum(post.belief.values()) - 1.0) < 1e-12
    assert all(0.0 <= p <= 1.0 for p in post.belief.values())


@given(priors(), models(detecting=False), readings())
def test_posterior_equals_brute_force_enumeration_of_the_joint(prior, model, obs):
    # Enumerate the whole joint P(threat, reading_1, ..., reading_k) exactly, then condition.
    joint: dict[tuple[str, tuple[str, ...]], Fraction] = {}
    for t in THREATS:
        for combo in product(*(s.readings for s in SENSORS)):
            p = Fraction(prior[t])
            for s, r in zip(SENSORS, combo, strict=True):
                p *= Fraction(model.tables[s.id][t][r])
            joint[(t, combo)] = p
    observed = tuple(obs[s.id] for s in SENSORS)
    evidence = sum(p for (t, c), p in joint.items() if c == observed)
    post = posterior(prior, model, obs)
    for t in THREATS:
        assert abs(float(joint[(t, observed)] / evidence) - post.belief[t]) < 1e-12


def _without(model: ObservationModel, sensor_id: str) -> ObservationModel:
    keep = tuple(s for s in model.sensors if s.id != sensor_id)
    return ObservationModel(keep, model.threats, {s.id: model.tables[s.id] for s in keep})


@given(priors(), models(detecting=True), readings(), st.sampled_from(SENSORS))
def test_a_positive_reading_never_lowers_the_belief_in_the_threat_it_detects(
    prior, model, obs, sensor
):
    threat = sensor.detects[0]
    rest = {k: v for k, v in obs.items() if k != sensor.id}
    before = posterior(prior, _without(model, sensor.id), rest).belief[threat]
    after = posterior(prior, model, {**rest, sensor.id: sensor.positive[0]}).belief[threat]
    assert after >= before - 1e-12
    # ... and "no detection" (any negative reading, pooled) never raises it.
    pooled = Sensor(sensor.id, sensor.label, ("pos", "neg"), sensor.detects, ("pos",), "neg")
    binary = {
        t: {
            "pos": model.tables[sensor.id][t][sensor.positive[0]],
            "neg": sum(model.tables[sensor.id][t][r] for r in sensor.negative),
        }
        for t in THREATS
    }
    others = _without(model, sensor.id)
    pooled_model = ObservationModel(
        (*others.sensors, pooled), THREATS, {**others.tables, sensor.id: binary}
    )
    lower = posterior(prior, pooled_model, {**rest, sensor.id: "neg"}).belief[threat]
    assert lower <= before + 1e-12


def test_a_combination_the_model_deems_impossible_keeps_the_prior_and_is_marked():
    tables = {
        "camera": {t: {"true": 0.0, "false": 1.0} for t in THREATS},
        "microphone": {t: {"nobody": 0.5, "friendly": 0.5, "suspicious": 0.0} for t in THREATS},
        "nbc": {t: {"true": 0.5, "false": 0.5} for t in THREATS},
    }
    model = ObservationModel(SENSORS, THREATS, tables)
    prior = {"none": 0.6, "armed": 0.2, "nbc": 0.2}
    post = posterior(prior, model, {"camera": "true", "microphone": "nobody", "nbc": "false"})
    assert post.impossible
    assert dict(post.belief) == prior
