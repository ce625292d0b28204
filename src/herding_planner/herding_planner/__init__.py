"""
Herding by caging: the planner.

The algorithms (cage verification, safe moves, cage acquisition, the RRT caging
planner) live in ROS-free modules of this package so that they can be imported and
tested without rclpy; the planner node is a thin shell over them.
"""
