"""The whole system, every node a process over DDS under simulated time: the demo command
herds a sheep into the goal on a small map, and no sheep escapes -- checked here from the
mission log with the caging core, independently of what the planner reports."""
import json
import subprocess

from herding_sheep_sim.mission_check import check_escapes
from herding_sheep_sim.mission_log import read_mission_log
from ros_harness import node_executable

DONE, HERDING, REPULSION = 5, 2, 3


def test_demo_herds_the_flock_into_the_goal_without_an_escape(tmp_path):
    out = tmp_path / "mission"
    run = subprocess.run([str(node_executable("herding_sheep_sim", "herding_demo")), "--map", "lab_small",
                          "--herders", "4", "--sheep", "1", "--time-limit", "240", "--output", str(out)],
                         capture_output=True, text=True, timeout=280)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "SUCCESS" in run.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["steps"] > 0
    log = read_mission_log(out / "mission.jsonl")
    phases = [p["phase"] for p in log.phases]
    assert HERDING in phases and REPULSION in phases and phases[-1] == DONE
    check = check_escapes(log)
    assert check.caged_from is not None and check.records_checked > 100
    assert check.escapes == 0, f"escape at t = {check.first_escape} s"
    # The log ends with the sheep in the goal region (2.7..3.8 x 0.9..2.1).
    x, y = log.sheep[-1, 0]
    assert 2.7 <= x <= 3.8 and 0.9 <= y <= 2.1
    for name in ("trajectories.png", "p_max.png"):
        assert (out / name).stat().st_size > 10_000
