# A herder's mocap bridge, about itself: published at a low rate on /<herder>/bridge_status
# (and at once when it changes), so that the planner knows the bridge is alive and a
# user sees from the workstation why a herder stands still.

std_msgs/Header header     # stamp: the bridge's clock; frame_id: the herder's body frame
string herder_name
bool driving               # false: the wheels are commanded to zero
uint32 step                # the phase command (Phase.step) the bridge is acting on; 0 before any
string fault               # why the wheels are stopped by the watchdog; empty when there is no fault
