# Parameters of the sheep node (herding_sheep_sim sheep).
/**:
  ros__parameters:
    use_sim_time: true
    map: lab_narrow_passage
    sheep_names: [sheep_0, sheep_1]
    herder_names: [herder_0, herder_1, herder_2, herder_3, herder_4, herder_5]
    modes: [wander]          # per sheep or one for all: wander | escape | away_from_goal | module:Class
    herding_speed: 0.08      # v_s^H [m/s]
    repulsion_speed: 0.2     # v_R of eq. (6) [m/s]
    spacing: 0.3             # [m]
    robot_radius: 0.12       # [m]
    control_rate: 20.0       # [Hz]
    pose_timeout: 0.5        # [s]
    herder_max_plausible_speed: 0.5  # faster herder poses are mocap glitches [m/s]
    herder_jump_confirm: 500 # poses that confirm a herder's jump (5 s at 100 Hz)
    seed: 0
