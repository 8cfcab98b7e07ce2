"""The assessment a building was shown with, kept until the participant's choice resolves it.

``Robot.assess`` is a pure function of (robot spec, robot state, readings, building, route
reason): the readings come from the config alone and the state is the mission run's,
unchanged between showing and resolving (the encounter's ``state_digest`` proves it).  So
the assessment computed when the building was shown can be reused on resolve instead of
being computed again.  The one side effect of assessing is the robot's random stream
(ε-greedy exploration draws from it), so the stream's state after assessing is kept too
and put back on the restored robot.

This is a memo, not participant state: a miss (another worker process, a restart, an
evicted entry) recomputes exactly what the original code computed.  Entries are taken out
when used (each shown building is resolved once) and the memo is bounded.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any

from trustscout.domain.robot import Assessment, Robot
from trustscout.study.robot_factory import RobotSetup

LIMIT = 4096
Key = tuple[int, str, str, int, str]

_lock = threading.Lock()
_memo: OrderedDict[Key, tuple[RobotSetup, Assessment, Any]] = OrderedDict()


def _key(setup: RobotSetup, state_digest: str, mission_id: str, index: int, reason: str) -> Key:
    return (id(setup), state_digest, mission_id, index, reason)


def keep(setup: RobotSetup, robot: Robot, a: Assessment, mission_id: str, index: int,
         reason: str) -> None:
    """Remember ``a`` (just computed by ``robot``) and the robot's random stream after it."""
    entry = (setup, a, robot.rng.bit_generator.state)
    with _lock:
        _memo[_key(setup, a.state_digest, mission_id, index, reason)] = entry
        while len(_memo) > LIMIT:
            _memo.popitem(last=False)


def take(setup: RobotSetup, robot: Robot, state_digest: str, mission_id: str, index: int,
         reason: str) -> Assessment | None:
    """The kept assessment for this robot state, with ``robot``'s stream advanced as assessing
    would have; None when not kept (the caller assesses)."""
    with _lock:
        entry = _memo.pop(_key(setup, state_digest, mission_id, index, reason), None)
    if entry is None or entry[0] is not setup:
        return None
    robot.rng.bit_generator.state = entry[2]
    return entry[1]


def clear() -> None:
    with _lock:
        _memo.clear()
