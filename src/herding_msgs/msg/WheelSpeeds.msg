# Wheel speed command for a three-wheel omnidirectional herder.
#
# Units: rad/s of each wheel. Sign convention: a positive speed turns the wheel so
# that its rim contact point moves along the wheel's drive direction, which is the
# base's counter-clockwise tangent (seen from above, z up) at the wheel's mounting
# angle. Wheel i sits at angle wheel_angles[i] from the body x axis (forward).
# A pure counter-clockwise rotation of the base therefore gives three equal,
# positive speeds.

std_msgs/Header header            # frame_id: the herder's body frame
float64[3] speeds                 # [rad/s]
float64[3] wheel_angles           # mounting angles the speeds were computed for [rad]
