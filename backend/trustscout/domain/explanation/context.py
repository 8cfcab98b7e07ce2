"""The context every explanation renders from: the model's own numbers, rounded once.

Keys a template may use (also the sample context researchers' overrides are checked on):

``building``, ``recommendation`` (``gear``/``no_gear``), ``safe``, ``confidence`` (percent
of P(none) when safe, of 1 − P(none) when dangerous), ``p_threat``, ``confidence_text``,
``p_threat_text``, ``p_none_text`` (the same chances as said: "37%", "more than 99%",
"less than 1%"), ``belief`` (threat →
percent), ``readings`` (list of ``sensor``, ``label``, ``reading``, ``phrase``,
``positive``), ``sensors`` (believed reliability: ``label``, ``detects_label``, ``miss``,
``false_alarm``, ``detect``), ``route`` (``reason``), ``threshold``,
``threshold_gear_above``, ``threshold_always``, ``policy`` (``action``, ``clauses``),
``learning``, ``expected`` (recommendation → component → number), and after an outcome
``outcome`` (``building``, ``threat``, ``threat_label``, ``injured``, ``robot_correct``).
"""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from trustscout.domain.decision import Decision, Threshold
from trustscout.domain.explanation.data_context import chance_phrase
from trustscout.domain.rounding import Number, percent
from trustscout.domain.sensors import ObservationModel
from trustscout.domain.threats import ThreatSpace
from trustscout.domain.types import NO_GEAR, NONE_THREAT, Readings


def sensor_reliability(
    model: ObservationModel,
    threats: ThreatSpace,
    exact: Mapping[str, Mapping[str, Mapping[str, Fraction]]] | None = None,
) -> list[dict[str, Any]]:
    """Per sensor: miss rate on the threats it detects, false-alarm rate on ``none``.

    ``exact`` (sensor → threat → reading → Fraction) is the same model as ``model`` in
    exact arithmetic, where the robot has it (a model-based robot counting observations):
    the rates are then rounded from the exact ratio of counts.  ``other_alarms`` lists the
    false-alarm rate for each other threat the sensor does not detect whose rounded percent
    differs from the rate on ``none`` (a learning robot keeps those rows apart).
    """

    out = []
    for s in model.sensors:
        detected = [t for t in s.detects if t in model.threats]
        k = max(1, len(detected))
        if exact is not None:
            rows: Mapping[str, Mapping[str, Number]] = exact[s.id]
            zero: Number = Fraction(0)
        else:
            rows, zero = model.tables[s.id], 0.0
        # Averaged over detected threats only when a sensor detects several (equal weights).
        detect_x = sum((rows[t][r] for t in detected for r in s.positive), zero) / k
        miss_x = sum((rows[t][r] for t in detected for r in s.negative), zero) / k
        alarms = {t: percent(sum((rows[t][r] for r in s.positive), zero)) for t in model.threats}
        false_alarm = alarms[NONE_THREAT]
        others = [
            {"threat": t, "threat_label": threats.label(t), "false_alarm": alarms[t]}
            for t in model.threats
            if t != NONE_THREAT and t not in detected and alarms[t] != false_alarm
        ]
        out.append(
            {
                "id": s.id,
                "label": s.label,
                "detects_label": " or ".join(threats.label(t) for t in detected),
                "detect": percent(detect_x),
                "miss": percent(miss_x),
                "false_alarm": false_alarm,
                "other_alarms": others,
            }
        )
    return out


def assessment_context(
    *,
    building: str,
    readings: Readings,
    belief: Mapping[str, float],
    decision: Decision,
    threshold: Threshold,
    model: ObservationModel,
    threats: ThreatSpace,
    route_reason: str,
    policy_action: str | None,
    policy_clauses: list[str],
    learning: str,
    reliability: list[dict[str, Any]] | None = None,
    exact_belief: Mapping[str, Fraction] | None = None,
) -> dict[str, Any]:
    """``reliability`` may be passed precomputed: it changes only when the model does.

    ``exact_belief`` is the same posterior in rationals (where the model has exact
    rationals): percentages are then rounded from it, so an exact half rounds up.
    """
    safe = decision.recommendation == NO_GEAR
    shown: Mapping[str, Number] = exact_belief if exact_belief is not None else belief
    p_none = shown[NONE_THREAT]
    p_threat = 1 - p_none
    risk: str | None = chance_phrase(p_threat)
    # Only a chance on the advice's side of the threshold explains it (float noise aside).
    if threshold.p is not None and threshold.gear_at_or_above and (
        (float(p_threat) >= threshold.p - 1e-9) != (not safe)
    ):
        risk = None
    return {
        "building": building,
        "recommendation": decision.recommendation,
        "safe": safe,
        "confidence": percent(p_none if safe else p_threat),
        "p_threat": percent(p_threat),
        # The same chances as said: never "100%"/"0%" for a chance that is not 1 or 0.
        "confidence_text": chance_phrase(p_none if safe else p_threat),
        "p_threat_text": chance_phrase(p_threat),
        "p_none_text": chance_phrase(p_none),
        "risk": {"chance": risk},
        "belief": {t: percent(p) for t, p in shown.items()},
        "readings": [
            {
                "sensor": s.id,
                "label": s.label,
                "reading": readings[s.id],
                "phrase": s.phrase(readings[s.id]),
                "positive": readings[s.id] in s.positive,
            }
            for s in model.sensors
        ],
        "sensors": reliability if reliability is not None else sensor_reliability(model, threats),
        "route": {"reason": route_reason},
        "threshold": None if threshold.p is None else percent(threshold.p),
        "threshold_gear_above": threshold.gear_at_or_above,
        "threshold_always": threshold.always,
        "policy": {"action": policy_action, "clauses": policy_clauses},
        "learning": learning,
        "expected": {a: dict(c) for a, c in decision.components.items()},
    }
