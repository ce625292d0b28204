# Parameters of the planner node (herding_planner planner). Run it with
#   ros2 run herding_planner planner --ros-args --params-file share/herding_planner/config/planner.yaml
/**:
  ros__parameters:
    map: lab_narrow_passage          # shipped map name or a YAML map file
    goal_region: [0.0]               # [xmin, ymin, xmax, ymax] or x0, y0, x1, y1, ...; [0.0] = the map's goal
    herder_names: [herder_0, herder_1, herder_2, herder_3, herder_4, herder_5]
    sheep_names: [sheep_0, sheep_1]
    herder_speed: 0.2                # v_r [m/s]; the bridges' max_speed must not exceed it
    sheep_speed: 0.08                # v_s [m/s]
    repulsion_ratio: 1.0             # t_R / t_H
    safety_margin: 0.15              # d_CSM [m]
    sheep_spacing: 0.3               # [m]
    sheep_prediction: carried        # or repulsion (docs/results/repulsion_prediction.md)
    min_cage_margin: 0.12            # [m]
    acquisition_mode: smallest_cage  # or fewest_herders
    planning_time_limit: 10.0        # [s] of CPU per attempt (the planning process's own)
    planning_wall_limit: 60.0        # [s] wall-clock cap per attempt
    seed: 0
    autostart: true
    control_rate: 100.0              # [Hz]: a phase ends at a tick
    monitor_rate: 5.0                # [Hz]
    heartbeat_rate: 10.0             # [Hz]
    pose_timeout: 1.0                # [s]
    step_slack: 0.02                 # [m]
    recovery_margin: 0.06            # [m] a thinner cage is widened before planning; 0: never
    widening_reserve: 0.01           # [m] path steps keep this above step_slack for widening moves
    bridge_timeout: 2.0              # [s] of wall time; 0: do not watch the bridges
    herder_lost_timeout: 5.0         # [s] without a pose in a mission -> failed; 0: hold until seen
    mission_record: "~/.ros/herding_mission.json"  # a planner restarted mid-mission resumes it; "" = none
    mission_record_max_age: 120.0    # [s] of wall time; an older record is not resumed
