"""
Herding by caging: sheep behaviour models and the simulated world.

The behaviours and the world's integration are ROS-free modules; the sheep node and
the world node only convert messages and call them.
"""
