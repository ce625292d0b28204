# Parameters of one herder's mocap bridge. Run it with
#   ros2 run herding_bridge mocap_bridge --ros-args -r __node:=mocap_bridge_herder_0 \
#     --params-file share/herding_bridge/config/mocap_bridge.yaml -p robot_names:=[herder_0]
/**:
  ros__parameters:
    robot_names: [herder_0]
    pose_topic: vicon/{name}/{name}   # relative: resolved in the node's namespace
    max_speed: 0.2            # v_r [m/s]; must match the planner's
    gain: 20.0                # [1/s]; settles within the planner's settle_time (docs/deployment.md)
    position_tolerance: 0.001 # [m]; a thin cage's steps are a few mm
    heading: 0.0              # [rad]
    heading_gain: 2.0         # [1/s]
    max_yaw_rate: 1.0         # [rad/s]
    wheel_angles_deg: [90.0, 210.0, 330.0]
    wheel_radius: 0.03        # [m]
    base_radius: 0.10         # [m]
    max_wheel_speed: 20.0     # [rad/s]
    pose_timeout: 0.1         # [s]
    plan_timeout: 0.5         # [s]
    link_timeout: 0.2         # [s] of wall time without a pose or a phase flag
    max_plausible_speed: 1.0  # [m/s]
    control_rate: 50.0        # [Hz]
    status_rate: 5.0          # [Hz] of /<herder>/bridge_status
