"""
Herding by caging: the runtime every node shares.

The node runner, the QoS profiles, the mission phases, the motion-capture pose
watchdog and the phase expiry. Only the standard library, numpy and rclpy: the
herders' Raspberry Pis build this package with the bridge.
"""
