"""Omni-wheel kinematics, waypoint control and the pose watchdog (no ROS)."""

import math

from herding_bridge.omni_kinematics import OmniBase
from herding_bridge.waypoint_control import WaypointController, world_to_body
from herding_common.frames import yaw_from_quaternion
from herding_common.pose_watchdog import PoseWatchdog
import numpy as np
import pytest

BASE = OmniBase(
    wheel_angles=(math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6),
    wheel_radius=0.05,
    base_radius=0.1,
    max_wheel_speed=100.0,
)


def test_pure_forward_motion_turns_the_front_wheel_not_at_all_and_the_rear_wheels_oppositely():
    w, scale = BASE.wheel_speeds(0.5, 0.0, 0.0)
    assert scale == 1.0
    # Wheel at 90 deg drives along -x: a forward move needs -v/r from it; at 210 and 330 deg
    # the tangents are (+1/2, -sqrt3/2) and (+1/2, +sqrt3/2): +v/(2r) each.
    np.testing.assert_allclose(w, [-10.0, 5.0, 5.0], atol=1e-12)


def test_pure_sideways_motion():
    w, _ = BASE.wheel_speeds(0.0, 0.5, 0.0)
    rim = math.sqrt(3) / 2 * 0.5  # |cos 210 deg| * vy
    np.testing.assert_allclose(w, [0.0, -rim / 0.05, rim / 0.05], atol=1e-12)


def test_pure_rotation_turns_every_wheel_the_same_positive_way():
    w, _ = BASE.wheel_speeds(0.0, 0.0, 2.0)
    np.testing.assert_allclose(w, [4.0, 4.0, 4.0], atol=1e-12)  # wz * R / r


def test_forward_kinematics_inverts_inverse():
    rng = np.random.default_rng(1)
    for twist in rng.normal(size=(20, 3)):
        w, scale = BASE.wheel_speeds(*twist)
        np.testing.assert_allclose(BASE.body_twist(w), twist * scale, atol=1e-12)


def test_wheel_limit_scales_all_wheels_and_keeps_the_direction():
    base = OmniBase(wheel_radius=0.05, base_radius=0.1, max_wheel_speed=2.0)
    w, scale = base.wheel_speeds(0.3, 0.2, 0.5)
    assert scale < 1.0
    assert np.max(np.abs(w)) == pytest.approx(2.0)
    twist = base.body_twist(w)
    np.testing.assert_allclose(twist / scale, [0.3, 0.2, 0.5], atol=1e-12)


def test_bad_geometry_and_bad_twists_are_refused():
    with pytest.raises(ValueError, match='span'):
        OmniBase(wheel_angles=(0.0, 0.0, math.pi))
    with pytest.raises(ValueError, match='wheel_radius'):
        OmniBase(wheel_radius=0.0)
    with pytest.raises(ValueError, match='finite'):
        BASE.wheel_speeds(math.nan, 0.0, 0.0)


def test_controller_caps_speed_and_rotates_into_the_body_frame():
    c = WaypointController(gain=5.0, max_speed=0.2, heading=0.0)
    v = c.world_velocity((0.0, 0.0), (1.0, 0.0))
    np.testing.assert_allclose(v, [0.2, 0.0])
    np.testing.assert_allclose(c.world_velocity((0.0, 0.0), (0.01, 0.0)), [0.05, 0.0])
    np.testing.assert_allclose(c.world_velocity((0.0, 0.0), (0.001, 0.0)), [0.0, 0.0])
    # A thin cage's step is a few millimetres: it is driven, not taken as arrived.
    np.testing.assert_allclose(c.world_velocity((0.0, 0.0), (0.003, 0.0)), [0.015, 0.0])
    # Facing +y (yaw 90 deg), a world +x move is the body's -y.
    bx, by, wz = c.body_twist((0.0, 0.0), math.pi / 2, (1.0, 0.0))
    assert (bx, by) == pytest.approx((0.0, -0.2))
    assert wz == pytest.approx(-1.0)  # turning back to heading 0, at the yaw-rate cap
    assert world_to_body(1.0, 0.0, 0.0) == (1.0, 0.0)
    assert yaw_from_quaternion(0.0, 0.0, math.sin(0.3), math.cos(0.3)) == pytest.approx(0.6)


def test_watchdog_rejects_occlusion_signatures_and_jumps_and_times_out():
    dog = PoseWatchdog(pose_timeout=0.1, max_speed=1.0, confirm=3, jump_slack=0.0)
    assert dog.fresh_pose(0.0) is None
    assert dog.offer(1.0, 1.0, 0.0, 0, 0, 0, 1, 0.00) == ''
    assert 'NaN' in dog.offer(math.nan, 1.0, 0.0, 0, 0, 0, 1, 0.01)
    assert 'origin' in dog.offer(0.0, 0.0, 0.0, 0, 0, 0, 1, 0.01)
    assert 'quaternion' in dog.offer(1.0, 1.0, 0.0, 0, 0, 0, 0, 0.01)
    assert dog.offer(1.005, 1.0, 0.0, 0, 0, 0, 1, 0.01) == ''
    assert dog.fresh_pose(0.05) is not None
    assert dog.fresh_pose(0.2) is None and 'stale' in dog.last_problem
    # A jump of 1 m in 10 ms is rejected until three poses agree with it.
    assert 'jumped' in dog.offer(2.0, 1.0, 0.0, 0, 0, 0, 1, 0.02)
    assert dog.fresh_pose(0.02) is None
    assert 'jumped' in dog.offer(2.0, 1.0, 0.0, 0, 0, 0, 1, 0.03)
    assert dog.offer(2.0, 1.0, 0.0, 0, 0, 0, 1, 0.04) == ''
    assert dog.fresh_pose(0.04).x == 2.0
