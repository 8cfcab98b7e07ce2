"""Learning robots over the hand-built 2016 world of ``tests.support.models``."""

from __future__ import annotations

from tests.support.models import model_2016, reward, threat_space

from trustscout.domain.explanation.learning_templates import LEARNING_TEMPLATES
from trustscout.domain.explanation.render import Explainer
from trustscout.domain.explanation.templates import POMDP_TEMPLATES
from trustscout.domain.learning.spec import LearningSpec
from trustscout.domain.robot import RobotSpec
from trustscout.domain.sensors import ObservationModel

EXPLAINER = Explainer({**POMDP_TEMPLATES, **LEARNING_TEMPLATES})


def broken_camera() -> ObservationModel:
    """The world's camera never detects anyone (true miss rate 1.0)."""
    m = model_2016()
    return m.with_table("camera", {t: {"true": 0.0, "false": 1.0} for t in m.threats})


def learning_spec(mode: str, **kw: object) -> RobotSpec:
    return RobotSpec(threat_space(), model_2016(), reward(), EXPLAINER, LearningSpec(mode, **kw))  # type: ignore[arg-type]
