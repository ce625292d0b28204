# Parameters of the simulated world (herding_sheep_sim simulated_world). It is the clock:
# do not set use_sim_time on it.
/**:
  ros__parameters:
    map: lab_narrow_passage
    herder_names: [herder_0, herder_1, herder_2, herder_3, herder_4, herder_5]
    sheep_names: [sheep_0, sheep_1]
    herder_start: [0.0]      # x0, y0, x1, y1, ... [m]; [0.0] = a ring around the map's start sheep
    sheep_start: [0.0]
    robot_radius: 0.12       # [m]
    herder_max_speed: 0.3    # [m/s]
    sheep_max_speed: 0.25    # [m/s]
    command_timeout: 0.5     # [s]
    rate: 100.0              # [Hz] of simulated time
    real_time_factor: 1.0
    mocap_noise: 0.0         # [m]
    mocap_latency: 0.0       # [s]
    mocap_dropout: 0.0
    mocap_faults: ['']       # 'subject:kind:start:end', kind origin | nan | stop
    seed: 0
