# The simulation's parameters, one file for both ways to start it: the demo
# (scripts/run_demo.sh, herding_bringup herding_demo) and simulation.launch.xml. The demo's
# options (--map, --herders, --seed, ...) override the values they name; with no options the
# demo and the launch file start the same nodes with the same parameters
# (tests/test_launch_files.py checks it).
/simulated_world:
  ros__parameters:
    # The world is the clock (/clock): no use_sim_time here.
    map: lab_narrow_passage
    herder_names: [herder_0, herder_1, herder_2, herder_3, herder_4, herder_5]
    sheep_names: [sheep_0, sheep_1]
    rate: 100.0                # [Hz] of simulated time: the lab's mocap rate
    real_time_factor: 2.0
    seed: 0
    mocap_noise: 0.0           # [m]
    mocap_latency: 0.0         # [s]
    mocap_dropout: 0.0
/sheep:
  ros__parameters:
    use_sim_time: true
    map: lab_narrow_passage
    herder_names: [herder_0, herder_1, herder_2, herder_3, herder_4, herder_5]
    sheep_names: [sheep_0, sheep_1]
    modes: [wander]
    spacing: 0.3               # [m]
    seed: 0
/herding_planner:
  ros__parameters:
    use_sim_time: true
    map: lab_narrow_passage
    herder_names: [herder_0, herder_1, herder_2, herder_3, herder_4, herder_5]
    sheep_names: [sheep_0, sheep_1]
    autostart: false           # the demo sends the mission as a herding action
    repulsion_ratio: 1.0       # t_R / t_H
    sheep_spacing: 0.3         # [m]
    seed: 0
    # Attempts end at a number of tree nodes, not of CPU seconds (about 6 s of search on a
    # 2-core laptop), so that a seed gives the same plans on any machine or load.
    planning_node_budget: 100000
