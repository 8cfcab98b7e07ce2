from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from trustscout.cli import main

CFG = "experiment_configs/wang2016.yaml"
COND = "good-confidence-yes-robot"


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_assess_json_has_the_documented_fields(capsys):
    code, out, _ = run(
        capsys,
        "robot",
        "assess",
        "--config",
        CFG,
        "--condition",
        COND,
        "--readings",
        "camera=true,microphone=suspicious,nbc=false",
        "--json",
    )
    data = json.loads(out)
    assert code == 0
    assert set(data) == {"belief", "values", "recommendation", "threshold", "explanations", "shown"}
    assert data["recommendation"] == "gear" and data["threshold"] == 0.5
    assert abs(sum(data["belief"].values()) - 1) < 1e-12
    assert data["shown"] == ["decision", "S"]
    assert {"S", "A", "P", "Omega", "O", "R", "policy_belief", "policy_readings"} <= set(
        data["explanations"]
    )


def test_assess_bad_input_is_one_clear_line(capsys):
    for readings, needle in [
        ("camera=true,microphone=suspicious", "missing reading for sensor 'nbc'"),
        ("camera=maybe,microphone=suspicious,nbc=false", "cannot read 'maybe'"),
        ("camera=true,microphone=suspicious,nbc=false,radar=1", "unknown sensor 'radar'"),
        ("camera", "must look like sensor=value"),
    ]:
        code, out, err = run(
            capsys, "robot", "assess", "--config", CFG, "--condition", COND, "--readings", readings
        )
        assert code != 0 and out == ""
        assert len(err.strip().splitlines()) == 1 and needle in err


def test_an_unknown_condition_is_one_clear_line(capsys):
    code, _, err = run(
        capsys,
        "robot",
        "assess",
        "--config",
        CFG,
        "--condition",
        "nope",
        "--readings",
        "camera=true,microphone=suspicious,nbc=false",
    )
    assert code == 2 and "unknown condition 'nope'" in err and len(err.strip().splitlines()) == 1


def test_conditions_json_maps_every_cell_to_its_levels(capsys):
    code, out, _ = run(capsys, "study", "conditions", CFG, "--json")
    data = json.loads(out)
    assert code == 0 and len(data) == 60
    assert data["broken_camera-sensors-no-dog"] == {
        "ability": "broken_camera",
        "explanation": "sensors",
        "acknowledgement": "no",
        "embodiment": "dog",
    }


def test_preview_shows_the_broken_camera_errors_and_acknowledgements(capsys):
    code, out, _ = run(
        capsys, "study", "preview", CFG, "--condition", "broken_camera-sensors-yes-robot", "--json"
    )
    data = json.loads(out)
    first = data["missions"][0]["buildings"]
    wrong = [b for b in first if not b["robot_correct"]]
    assert code == 0 and len(wrong) == 3 and all(b["threat"] == "armed" for b in wrong)
    assert all("was wrong" in b["after"] for b in wrong)
    assert all(b["after"] == "" for b in first if b["robot_correct"])
    assert "My camera detects no one armed." in wrong[0]["text"]


def test_an_invalid_config_exits_non_zero_naming_the_field(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(Path(CFG).read_text().replace("threat: nbc", "threat: gas", 1))
    proc = subprocess.run(
        [sys.executable, "-m", "trustscout.cli", "study", "validate", str(bad)],
        capture_output=True,
        text=True,
    )
    assert (
        proc.returncode == 1 and "unknown threat 'gas'" in proc.stderr and str(bad) in proc.stderr
    )
