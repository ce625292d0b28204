# The simulated world's ground truth (a simulation has it, a lab does not): every
# subject's true position beside the one its motion capture last delivered. Safety in
# simulation is judged on the true positions; the measured ones are kept for analysis.

std_msgs/Header header                    # stamp: simulated time of the true positions; frame_id: the world frame
string[] names                            # every subject, herders first, as the world was configured
geometry_msgs/Point[] true_positions      # [m], one per name
geometry_msgs/Point[] measured_positions  # [m], one per name, as last delivered on /vicon/<name>/<name>
                                          # (raw: a glitch shows here; NaN before the first delivery
                                          # and while the motion capture reports NaN)
