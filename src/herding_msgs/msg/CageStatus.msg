# Live cage monitor output: the measured configuration verified for every sheep.

std_msgs/Header header
uint32 step                 # Phase.step of the phase during which the status was measured
bool all_caged              # true only if every sheep is caged
herding_msgs/SheepCage[] sheep
float64 min_margin          # smallest margin over all sheep [m]
float64 p_max               # the paper's P_max: max over sheep and herders of p_d(distance)
