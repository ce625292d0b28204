"""
Bridge latency: mocap pose in -> cmd_vel out, over DDS, with N herders at 100 Hz.

    scripts/run_benchmark.sh bridge_latency [--herders 8] [--rate 100] [--seconds 20]

Starts one mocap_bridge process per herder (one node per herder, as on the robots), drives them
from this process (HERDING phase flags, waypoints, a pose per herder at ``--rate``),
and times every pose until the cmd_vel it causes. The pose's x carries a sequence
number in its last digits; the bridge's proportional command passes it on
(vx = gain * (target - x), below the speed cap), so every cmd_vel names the pose it
answers. Two figures: *bridge latency*, the pose's stamp (taken as it is sent) to the
cmd_vel's stamp (taken by the bridge as it publishes): one DDS hop in and the bridge's
work; and *round trip*, until this process has the cmd_vel: a second DDS hop and this
process's own Python receive queue (8 answers arrive together and wait their turn). The bridges'
watchdog timer is slowed to 1 Hz here so that nearly every
cmd_vel is an answer to a pose. Prints p50 / p99 / max latency and each bridge
process's CPU use (from /proc) over the measured window. Target: p99 <= 5 ms.
DDS stays on this machine (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), in a domain of its own.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

GAIN = 5.0  # the bridge's default proportional gain [1/s]
BASE_X, TARGET_X = 1.0, 1.02
STEP = 1e-5  # pose x per sequence number [m]
WRAP = 1000  # sequence numbers repeat after this many poses


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--herders', type=int, default=8)
    parser.add_argument('--rate', type=float, default=100.0, help='poses per herder per second')
    parser.add_argument('--seconds', type=float, default=20.0, help='measured window [s]')
    parser.add_argument('--warmup', type=float, default=5.0, help='seconds before measuring')
    return parser.parse_args()


def cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main() -> int:
    args = parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    lock = None
    if not os.environ.get('ROS_DOMAIN_ID'):
        from herding_bringup.mission_demo import free_domain_id

        domain, lock = free_domain_id()  # held until we exit
        os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='bridge-latency-logs-'))
    from ament_index_python.packages import get_package_prefix
    from geometry_msgs.msg import Point, PoseStamped, TwistStamped
    from herding_common.node_runner import lightest_executor
    from herding_msgs.msg import Phase, TeamWaypoints
    import rclpy
    from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy

    names = [f'herder_{i}' for i in range(args.herders)]
    exe = pathlib.Path(
        get_package_prefix('herding_bridge'), 'lib', 'herding_bridge', 'mocap_bridge'
    )
    logs = pathlib.Path(os.environ['ROS_LOG_DIR'])
    bridges = [
        subprocess.Popen(
            [
                str(exe),
                '--ros-args',
                '-r',
                f'__node:=mocap_bridge_{n}',
                '-p',
                f'robot_names:=[{n}]',
                '-p',
                'control_rate:=1.0',
                '-p',
                'max_speed:=0.2',
            ],
            stdout=open(logs / f'{n}.log', 'wb'),
            stderr=subprocess.STDOUT,
        )
        for n in names
    ]
    plan_qos = QoSProfile(
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    rclpy.init()
    node = rclpy.create_node('bridge_latency')
    # The bridges' own executor here too: this process stands in for the mocap system (its
    # own machine in the lab), and its Python must not take the cores the bridges are timed on.
    executor = lightest_executor()
    executor.add_node(node)
    sent: dict[tuple[int, int], float] = {}
    latencies: list[float] = []  # pose stamp -> cmd_vel stamp [s]
    round_trips: list[float] = []  # pose sent -> cmd_vel received here [s]
    state = {'k': 0, 'measure': False, 'sent': 0}
    phase_pub = node.create_publisher(Phase, '/herding/phase', plan_qos)
    wp_pub = node.create_publisher(TeamWaypoints, '/herding/waypoints', plan_qos)
    pose_pubs = [
        node.create_publisher(PoseStamped, f'/vicon/{n}/{n}', qos_profile_sensor_data)
        for n in names
    ]

    def heartbeat():
        msg = Phase()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.phase, msg.step = Phase.HERDING, 1
        phase_pub.publish(msg)

    def waypoints():
        msg = TeamWaypoints()
        msg.header.stamp = node.get_clock().now().to_msg()
        msg.step, msg.herder_names, msg.max_speed = 1, names, 0.2
        msg.targets = [Point(x=TARGET_X, y=float(i)) for i in range(len(names))]
        wp_pub.publish(msg)

    def poses():
        k = state['k'] = (state['k'] + 1) % WRAP
        for i, pub in enumerate(pose_pubs):
            msg = PoseStamped()
            msg.header.stamp = node.get_clock().now().to_msg()
            msg.header.frame_id = 'world'
            msg.pose.position.x, msg.pose.position.y = BASE_X + k * STEP, float(i)
            msg.pose.orientation.w = 1.0
            sent[(i, k)] = (
                time.perf_counter(),
                msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec,
            )
            pub.publish(msg)
            state['sent'] += state['measure']

    def answer(i: int, msg: TwistStamped):
        received = time.perf_counter()
        vx = msg.twist.linear.x
        if vx == 0.0 or not state['measure']:
            return
        k = int(round(((TARGET_X - vx / GAIN) - BASE_X) / STEP)) % WRAP
        start = sent.pop((i, k), None)  # the first answer only: later ones are watchdog ticks
        if start is not None and received - start[0] < 0.5:
            round_trips.append(received - start[0])
            latencies.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec - start[1])

    for i, n in enumerate(names):
        node.create_subscription(TwistStamped, f'/{n}/cmd_vel', lambda m, i=i: answer(i, m), 50)
    node.create_timer(0.1, heartbeat)
    node.create_timer(0.5, waypoints)
    node.create_timer(1.0 / args.rate, poses)
    try:
        end = time.monotonic() + args.warmup
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
        cpu0 = [cpu_seconds(b.pid) for b in bridges]
        own0 = cpu_seconds(os.getpid())
        t0 = time.monotonic()
        state['measure'] = True
        while time.monotonic() < t0 + args.seconds:
            executor.spin_once(timeout_sec=0.01)
        state['measure'] = False
        window = time.monotonic() - t0
        cpu = [(cpu_seconds(b.pid) - c) / window for b, c in zip(bridges, cpu0)]
        own = (cpu_seconds(os.getpid()) - own0) / window
    finally:
        for b in bridges:
            b.send_signal(signal.SIGINT)
        for b in bridges:
            try:
                b.wait(10)
            except subprocess.TimeoutExpired:
                b.kill()
        node.destroy_node()
        rclpy.try_shutdown()
    if not latencies:
        print('no cmd_vel answered a pose: see the bridge logs in', logs, file=sys.stderr)
        return 1
    ms, rt = np.array(latencies) * 1e3, np.array(round_trips) * 1e3
    print(
        f'bridge latency, pose in -> cmd_vel out over DDS: {args.herders} herders x '
        f'{args.rate:g} Hz, {args.seconds:g} s, {os.cpu_count()} CPUs'
    )
    print(
        f'  answered poses     {len(ms)} of {state["sent"]} sent '
        f'({100 * len(ms) / max(1, state["sent"]):.1f} %)'
    )
    print(
        f'  bridge latency     p50 {np.percentile(ms, 50):.2f} ms, p99 '
        f'{np.percentile(ms, 99):.2f} ms (target <= 5 ms), max {ms.max():.2f} ms'
    )
    print(
        f'  round trip         p50 {np.percentile(rt, 50):.2f} ms, p99 '
        f'{np.percentile(rt, 99):.2f} ms, max {rt.max():.2f} ms'
    )
    print(
        f'  CPU per bridge     {100 * np.mean(cpu):.1f} % of one core (min {100 * min(cpu):.1f}, '
        f'max {100 * max(cpu):.1f})'
    )
    print(f'  CPU of this process (poses out, commands in) {100 * own:.1f} % of one core')
    return 0


if __name__ == '__main__':
    sys.exit(main())
