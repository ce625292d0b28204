# The team's targets for one step of the plan: where each herder must be at the end
# of the HERDING phase of step `step`. Positions are in header.frame_id (the mocap
# world frame, z-up, metres); z is ignored.

std_msgs/Header header
uint32 step                        # the Phase.step these targets belong to (drive to them only in that phase)
string[] herder_names              # herder i drives to targets[i]
geometry_msgs/Point[] targets      # [m]
float64 herding_duration           # T: the herding phase this step was planned with [s]
float64 max_speed                  # v_r: the herder speed the step was planned with [m/s]
