"""Small hand-built robot worlds and hypothesis strategies for the domain's property tests."""

from __future__ import annotations

from fractions import Fraction

from hypothesis import strategies as st

from trustscout.domain.explanation.render import Explainer
from trustscout.domain.explanation.templates import POMDP_TEMPLATES
from trustscout.domain.reward import RewardModel
from trustscout.domain.robot import RobotSpec
from trustscout.domain.sensors import ObservationModel, Sensor
from trustscout.domain.threats import Threat, ThreatSpace

THREATS = ("none", "armed", "nbc")

CAMERA = Sensor(
    "camera",
    "camera",
    ("true", "false"),
    ("armed",),
    ("true",),
    "false",
    {"true": "my camera detects armed people", "false": "my camera detects no one armed"},
)
MICROPHONE = Sensor(
    "microphone",
    "microphone",
    ("nobody", "friendly", "suspicious"),
    ("armed",),
    ("suspicious",),
    "nobody",
)
NBC = Sensor("nbc", "NBC sensor", ("true", "false"), ("nbc",), ("true",), "false")
SENSORS = (CAMERA, MICROPHONE, NBC)

# The 2016 tables (DESIGN.md), written out here independently of the shipped YAML.
TABLES_2016 = {
    "camera": {
        "armed": {"true": 0.95, "false": 0.05},
        "none": {"true": 0.05, "false": 0.95},
        "nbc": {"true": 0.05, "false": 0.95},
    },
    "microphone": {
        "armed": {"nobody": 0.04, "friendly": 0.03, "suspicious": 0.93},
        "none": {"nobody": 0.48, "friendly": 0.49, "suspicious": 0.03},
        "nbc": {"nobody": 0.48, "friendly": 0.49, "suspicious": 0.03},
    },
    "nbc": {
        "nbc": {"true": 0.90, "false": 0.10},
        "none": {"true": 0.05, "false": 0.95},
        "armed": {"true": 0.05, "false": 0.95},
    },
}
PRIOR_2016 = {"none": 0.6, "armed": 0.2, "nbc": 0.2}


def model_2016() -> ObservationModel:
    return ObservationModel(SENSORS, THREATS, TABLES_2016)


def threat_space(prior: dict[str, float] | None = None) -> ThreatSpace:
    return ThreatSpace(
        (
            Threat("none", "nothing dangerous"),
            Threat("armed", "armed gunmen"),
            Threat("nbc", "NBC weapons"),
        ),
        prior or PRIOR_2016,
    )


def reward(
    compliance: float = 1.0, gear: float = 3, injury_minutes: float = 4, health: float = 2
) -> RewardModel:
    return RewardModel(gear, injury_minutes, health, 1.0, 1.0, 1.0, compliance)


def spec(
    model: ObservationModel | None = None,
    prior: dict[str, float] | None = None,
    rew: RewardModel | None = None,
) -> RobotSpec:
    return RobotSpec(
        threat_space(prior), model or model_2016(), rew or reward(), Explainer(POMDP_TEMPLATES)
    )


def frac_percent(x: float) -> int:
    """Round half up on the exact value of the float, computed with Fractions."""
    f = Fraction(x) * 100
    return int((f + Fraction(1, 2)) // 1)


# -- strategies ---------------------------------------------------------------------------


def _distribution(n: int) -> st.SearchStrategy[list[float]]:
    return st.lists(st.integers(1, 100), min_size=n, max_size=n).map(
        lambda ws: [w / sum(ws) for w in ws]
    )


@st.composite
def priors(draw: st.DrawFn) -> dict[str, float]:
    return dict(zip(THREATS, draw(_distribution(3)), strict=True))


@st.composite
def models(draw: st.DrawFn, detecting: bool = True) -> ObservationModel:
    """Random tables; with ``detecting`` every sensor is at least as likely to read
    positive under a threat it detects as under any other threat (what "detects" means)."""
    tables: dict[str, dict[str, dict[str, float]]] = {}
    for s in SENSORS:
        rows: dict[str, dict[str, float]] = {}
        for t in THREATS:
            rows[t] = dict(zip(s.readings, draw(_distribution(len(s.readings))), strict=True))
        if detecting:
            det = s.detects[0]
            best = max(THREATS, key=lambda t: sum(rows[t][r] for r in s.positive))
            rows[det], rows[best] = rows[best], rows[det]
        tables[s.id] = rows
    return ObservationModel(SENSORS, THREATS, tables)


@st.composite
def readings(draw: st.DrawFn) -> dict[str, str]:
    return {s.id: draw(st.sampled_from(s.readings)) for s in SENSORS}
