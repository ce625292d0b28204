"""ROS time stamps as seconds (builtin_interfaces/Time -> float)."""


def stamp_seconds(stamp) -> float:
    """[s] of a builtin_interfaces/Time (a header's stamp)."""
    return stamp.sec + 1e-9 * stamp.nanosec
