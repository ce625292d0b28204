# The herding phase the team is in, published by the planner whenever it changes
# (and re-published at a low rate so late joiners learn it).
#
# The paper's motion process alternates HERDING phases (herders move, sheep may go
# anywhere at bounded speed) and REPULSION phases (herders hold still, sheep move
# away from the nearest herder). The other values frame a mission.

uint8 IDLE = 0       # no mission; herders hold position
uint8 ACQUIRING = 1  # herders drive to the initial cage (paper section 6)
uint8 HERDING = 2    # herders move to the step's waypoints
uint8 REPULSION = 3  # herders hold still; sheep are repelled
uint8 HOLDING = 4    # the planner is holding the cage (re-planning, fault); herders hold still
uint8 DONE = 5       # every sheep is in the goal region; herders hold position

# stamp: when this message was sent, not when the phase started: the planner re-sends the
# current phase at its heartbeat rate, freshly stamped, and a bridge stops its herder when
# the newest flag is older than its plan_timeout. The phase starts when a flag with a new
# step arrives (a HERDING phase then lasts `duration`).
std_msgs/Header header
uint8 phase
uint32 step              # sequence number of this phase command; waypoints with the same step belong to it
float64 duration         # planned duration of this phase [s]; 0 when open-ended
string reason            # why the planner is in this phase (most useful for HOLDING)
