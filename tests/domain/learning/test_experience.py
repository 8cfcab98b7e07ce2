from __future__ import annotations

from tests.domain.learning.learning_support import broken_camera, learning_spec

from trustscout.domain.learning import experience
from trustscout.domain.robot import Robot


def test_record_counts_visits_and_threats_per_combination():
    data = experience.empty()
    for t in ("none", "armed", "none", "nbc"):
        experience.record(data, "k", t)
    assert experience.visits(data, "k") == 4
    assert experience.threat_present(data, "k") == 2
    assert experience.visits(data, "other") == 0


def test_pre_experience_arrives_with_data_from_the_true_model_on_the_robots_stream():
    spec = learning_spec("model_free", pre_experience=91, world_model=broken_camera())
    a, b, c = Robot.fresh(spec, 1), Robot.fresh(spec, 1), Robot.fresh(spec, 2)
    visits = a.learning["experience"]["visits"]
    assert sum(visits.values()) == 91
    assert not any(k.startswith("camera=true") for k in visits)  # the true camera is broken
    assert a.digest() == b.digest() and a.digest() != c.digest()
    assert a.state()["steps"] == 0  # pre-experience is not a mission building


def test_sensor_counts_split_the_combination_counts_by_sensor():
    data = experience.empty()
    experience.record(data, "camera=false,nbc=true", "nbc")
    experience.record(data, "camera=true,nbc=true", "nbc")
    counts = experience.sensor_counts(data)
    assert counts["camera"]["nbc"] == {"false": 1, "true": 1}
    assert counts["nbc"]["nbc"] == {"true": 2}
