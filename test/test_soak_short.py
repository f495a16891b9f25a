"""bench/soak.py runs and reports sane figures, in an 18-second version.

The soak's targets (10 minutes at 1000 Hz: 99.9 % delivered, memory flat,
p50 steady) are printed by the soak itself, not tested: on a shared
two-core machine they depend on what else runs. What is tested is that the
soak works end to end and that the node does its job at a rate it keeps up
with everywhere: at 200 Hz (5 ms per message, some 20x the node's cost per
message) at least 99 % of joint states reach /tf, none twice, and every
figure is in a plausible range.
"""

import json
import math
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOAK = os.path.join(ROOT, "bench", "soak.py")
RATE = 200
SECONDS = 18
DEADLINE = 120


@pytest.fixture(scope="module")
def soak(tmp_path_factory):
    if shutil.which("rosrun") is None or subprocess.run(
            ["rospack", "find", "lirl15"], capture_output=True).returncode != 0:
        pytest.skip("needs the catkin workspace: run through ./run test")
    report = tmp_path_factory.mktemp("soak") / "soak.json"
    result = subprocess.run(
        [sys.executable, SOAK, "--minutes", str(SECONDS / 60), "--rate", str(RATE),
         "--interval", "6", "--sample", "2", "--warmup", "6", "--json", str(report)],
        capture_output=True, text=True, timeout=DEADLINE, stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout, json.loads(report.read_text())


def test_prints_a_row_per_interval_and_the_three_targets(soak):
    stdout, summary = soak
    rows = [line for line in stdout.splitlines() if line.startswith("|") and "---" not in line]
    assert len(rows) == 1 + len(summary["intervals"]) == 4   # the header, 3 intervals
    for target in ("delivered", "node RSS", "p50 latency"):
        line = next(line for line in stdout.splitlines() if line.strip().startswith(target))
        assert line.endswith(("MET", "MISSED")), line


def test_the_node_delivers_what_the_player_sends(soak):
    _, summary = soak
    assert summary["sent"] >= 0.5 * RATE * SECONDS          # the player ran
    assert summary["achieved_rate"] <= 1.05 * RATE
    assert summary["delivered"] >= 99.0
    assert summary["repeated"] == 0
    for row in summary["intervals"]:
        assert row["sent"] > 0 and row["received"] <= row["sent"]


def test_latency_cpu_and_memory_are_plausible(soak):
    _, summary = soak
    for row in summary["intervals"]:
        assert 0.0 < row["p50"] <= row["p90"] <= row["p99"] <= row["max"] < 10_000.0
        assert 0.0 < row["node_cpu"] < 200.0 and 0.0 < row["player_cpu"] < 200.0
        assert 10.0 < row["rss"] < 1024.0
    assert math.isfinite(summary["rss_growth"])
    assert set(summary["targets"]) == {"delivery", "memory", "p50_steady"}
