"""
Herding by caging: the motion-capture bridge of one omnidirectional herder.

Depends on nothing beyond rclpy, the message packages and numpy, so that it installs
on a Raspberry Pi with a plain ROS 2 Jazzy.
"""
