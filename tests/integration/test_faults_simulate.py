"""`trustscout simulate` on a server it starts itself: always-follow bots, running at once."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from tests.integration.sequences import as_dt, max_overlap, rows, sequence_problems
from tests.support.databases import fresh_database, load_config

N = 20


def test_always_follow_bots_comply_fully_overlap_in_time_and_stay_flagged(tmp_path: Path) -> None:
    with fresh_database("sqlite", tmp_path) as url:
        load_config(url)
        env = {**os.environ, "DATABASE_URL": url}
        cmd = [sys.executable, "-m", "trustscout.cli", "simulate", "--study", "demo",
               "--participants", str(N), "--concurrency", "10", "--human-model", "follow",
               "--seed", "3", "--json"]
        done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr[-2000:]
        summary = json.loads(done.stdout)
        assert summary["completed"] == N and summary["failed"] == 0
        conditions = summary["conditions"]
        assert set(conditions) == {"decision_only", "transparent", "faulty_camera"}  # looked up in the database
        assert sum(c["participants"] for c in conditions.values()) == N
        for c in conditions.values():
            assert c["compliance"] == 1.0
            # following the robot (a broken camera's too): every choice is the robot's
            assert c["correct_decisions"] == c["robot_correct"]
        assert "simulating" in done.stderr  # the progress bar

        sessions = rows(url, "SELECT simulated, status, started_at, ended_at FROM session")
        assert len(sessions) == N
        assert all(bool(s[0]) and s[1] == "completed" for s in sessions)
        # the server's own timestamps: sessions were in progress at the same time
        assert max_overlap([(as_dt(s[2]), as_dt(s[3])) for s in sessions]) >= 2
        followed = rows(url, "SELECT COUNT(*), SUM(CASE WHEN choice = recommendation THEN 1 ELSE 0 END) "
                             "FROM encounter")
        assert followed[0][0] > 0 and followed[0][0] == followed[0][1]
        assert sequence_problems(url) == []


def test_an_unknown_study_is_one_clear_line_and_exit_2(tmp_path: Path) -> None:
    with fresh_database("sqlite", tmp_path) as url:
        env = {**os.environ, "DATABASE_URL": url}
        done = subprocess.run([sys.executable, "-m", "trustscout.cli", "simulate", "--study", "nope",
                               "--participants", "2"], env=env, capture_output=True, text=True, timeout=120)
        assert done.returncode == 2
        assert done.stderr.strip().splitlines()[-1].startswith("error: no active study 'nope'")
