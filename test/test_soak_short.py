"""bench/soak.py runs and reports sane figures, in an 18-second version.

The soak's targets (10 minutes at 1000 Hz: 99.9 % delivered, memory flat,
p50 steady) are judged by the soak itself: on a shared two-core machine
whether a run meets them depends on what else runs, so what is tested is
that each verdict follows the run's figures (MET exactly when they meet the
target), that the soak works end to end, and that the node does its job at
a rate it keeps up with everywhere: at 200 Hz (5 ms per message, some 20x
the node's cost per message) at least 99 % of joint states reach /tf, none
twice, and every figure is in a plausible range.
"""

import json
import math
import os
import re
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


def test_prints_a_row_per_interval(soak):
    stdout, summary = soak
    rows = [line for line in stdout.splitlines() if line.startswith("|") and "---" not in line]
    assert len(rows) == 1 + len(summary["intervals"]) == 4   # the header, 3 intervals


def target_line(stdout, start, pattern):
    """The numbers of the target line that starts with ``start``, and its verdict."""
    line = next(line for line in stdout.splitlines() if line.strip().startswith(start))
    found = re.fullmatch(r"\s*" + pattern + r": (MET|MISSED)", line)
    assert found, line
    return [float(v) for v in found.groups()[:-1]], found.groups()[-1] == "MET"


def verdicts(stdout, summary):
    """Check each printed target against the figures; {target: MET?}.

    The targets are written here again: at least 99.9 % of joint states
    delivered over the run; the node's RSS at most 1 MiB above its RSS after
    the warm-up; the last interval's p50 latency within 25 % (or 0.05 ms,
    whichever is larger) of the first's.
    """
    intervals = summary["intervals"]
    sent, received = summary["sent"], summary["received"]
    assert sent == sum(r["sent"] for r in intervals) > 0
    assert received == sum(r["received"] for r in intervals)

    (delivered, threshold), delivery = target_line(
        stdout, "delivered", r"delivered (\S+) % \(target >= (\S+) %\)")
    assert threshold == 99.9
    assert delivered == pytest.approx(100.0 * received / sent, abs=5e-4)
    assert delivery == summary["targets"]["delivery"] == (100.0 * received / sent >= 99.9)

    (after_warmup, end, growth, threshold), memory = target_line(
        stdout, "node RSS", r"node RSS (\S+) MiB after \S+ s warm-up, (\S+) MiB at the end: "
        r"growth (\S+) MiB \(target < (\S+) MiB; .*\)")
    assert threshold == 1.0
    assert (after_warmup, end) == (round(summary["rss_after_warmup"], 2),
                                   round(summary["rss_end"], 2))
    rss_growth = summary["rss_end"] - summary["rss_after_warmup"]
    assert growth == pytest.approx(rss_growth, abs=5e-3)
    assert memory == summary["targets"]["memory"] == (rss_growth < 1.0)

    (first, last, allowed), steady = target_line(
        stdout, "p50 latency", r"p50 latency (\S+) ms in the first interval, (\S+) ms in "
        r"the last \(target: within (\S+) ms\)")
    p50_first, p50_last = intervals[0]["p50"], intervals[-1]["p50"]
    assert (first, last) == (round(p50_first, 3), round(p50_last, 3))
    drift = max(0.25 * p50_first, 0.05)
    assert allowed == round(drift, 3)
    assert steady == summary["targets"]["p50_steady"] == (abs(p50_last - p50_first) <= drift)
    return {"delivery": delivery, "memory": memory, "p50_steady": steady}


def test_each_target_is_judged_by_the_runs_figures(soak):
    """Which verdict an 18-second run on a shared machine earns is not fixed;
    that the verdict follows its figures is."""
    stdout, summary = soak
    verdicts(stdout, summary)


def made_up_run(delivered, rss_growth, p50_last):
    """The soak's summary and target lines for a run with these figures
    (3 intervals of 10,000 joint states, p50 0.2 ms in the first)."""
    sys.path.insert(0, os.path.join(ROOT, "bench"))
    try:
        import soak as soak_module
    finally:
        sys.path.remove(os.path.join(ROOT, "bench"))
    received = round(10_000 * delivered / 100.0)
    rows = [{"sent": 10_000, "received": received, "unmatched": 0, "repeated": 0,
             "max_gap": 5.0, "p50": p50, "node_cpu": 10.0, "player_cpu": 5.0}
            for p50 in (0.2, 0.21, p50_last)]
    cpu = {"node": 0.0, "player": 0.0, "master": 0.0, "monitor": 0.0}
    samples = [(t, cpu, 60.0 + (rss_growth if t > 5 else 0.0), 40.0) for t in range(0, 31, 5)]
    args = type("Args", (), {"rate": 1000.0})()
    summary = soak_module.summarise(rows, samples, 5.0, 10.0, 30.0, args, (1.0,), (1.0,))
    lines = []
    soak_module.print_summary(summary, lines.append)
    return "\n".join(lines), summary


@pytest.mark.parametrize("delivered, rss_growth, p50_last, expected", [
    (99.95, 0.5, 0.24, {"delivery": True, "memory": True, "p50_steady": True}),
    (99.85, 0.5, 0.24, {"delivery": False, "memory": True, "p50_steady": True}),
    (100.0, 1.25, 0.24, {"delivery": True, "memory": False, "p50_steady": True}),
    (100.0, 0.0, 0.26, {"delivery": True, "memory": True, "p50_steady": False}),
    (99.0, 3.0, 0.1, {"delivery": False, "memory": False, "p50_steady": False}),
])
def test_a_run_that_misses_a_target_is_told_so(delivered, rss_growth, p50_last, expected):
    assert verdicts(*made_up_run(delivered, rss_growth, p50_last)) == expected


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
