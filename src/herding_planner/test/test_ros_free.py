"""The algorithms import and run without rclpy (they are used off-robot and in tests)."""
import subprocess
import sys

MODULES = ["points", "potential", "cage_verification", "safe_moves", "enclosing_circle",
           "assignment", "workspace", "cage_acquisition", "maps", "team_motion", "guidance",
           "sheep_prediction", "rrt_caging_planner", "path_verification", "statistics_mode",
           "phase_scheduler", "cage_monitor", "subject_poses", "bridge_watch", "background_planning",
           "mission_record"]


def test_caging_core_does_not_import_rclpy():
    code = ("import sys\n"
            + "".join(f"import herding_planner.{m}\n" for m in MODULES)
            + "from herding_planner.cage_verification import verify_cage\n"
            + "assert verify_cage([[0, 0], [2, 0], [1, 2]], [[1, 0.7]]).all_caged\n"
            + "print(sorted(m for m in sys.modules if m.startswith('rcl')))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]"
