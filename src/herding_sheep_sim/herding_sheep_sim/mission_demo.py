"""The closed-loop demo: every node in its own process over DDS, one mission, a summary.

Starts the simulated world, the sheep node, one mocap bridge per herder (each in its
own namespace, as on the robots) and the planner, all with ``use_sim_time`` and all but
the planner at a lower CPU priority (``--sim-niceness``: they stand in for machines of
their own, and simulated time slows rather than the planner starving); records
the mission (mission_log.py) from an in-process recorder node; asks the planner for
the mission with the herding action; prints progress; and ends with a summary. In the
output folder: ``mission.jsonl`` (the log), ``trajectories.png`` (Figs. 10-13),
``p_max.png`` (Fig. 14), ``summary.json`` and every node's log under ``logs/``.
DDS stays on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) in a domain of
its own, unless ``--discovery subnet``; with ``--bridges external`` the bridges run
elsewhere (on the herders' Pis, or the multi-host test's namespaces) and the demo
waits for every one of them. ``--fail-herder herder_3:60`` stops that herder's bridge 60 s
(simulated) into the mission, as a robot that dies: its wheels stop, its bridge falls
silent, and the planner must notice and re-form the cage (paper Fig. 15).
"""
from __future__ import annotations

import argparse
import ctypes
import datetime
import fcntl
import json
import math
import os
import pathlib
import random
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

from herding_bridge.node_spin import NO_EVENTS_SUB, catch_stop_signals
from herding_planner.maps import map_from_spec
from herding_planner.subject_poses import SubjectPoses

from .mission_check import check_escapes
from .mission_figures import p_max_figure, trajectory_figure
from .mission_log import MissionLogWriter, finite_or_none, read_mission_log
from .scenario import default_names, default_start

PR_SET_PDEATHSIG = 1          # linux/prctl.h
PHASES = ["IDLE", "ACQUIRING", "HERDING", "REPULSION", "HOLDING", "DONE"]
GOAL_SETTLE = 1.0             # [s] of wall time between finding the planner and asking it
GOAL_ANSWER_TIMEOUT = 30.0    # [s] of wall time for its answer


def parse_args(argv=None):
    parser = argparse.ArgumentParser(prog="herding_demo", description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", default="lab_narrow_passage", help="shipped map name or YAML file")
    parser.add_argument("--herders", type=int, default=6, help="number of herders (>= 3)")
    parser.add_argument("--sheep", type=int, default=2, help="number of sheep (>= 1)")
    parser.add_argument("--modes", default="wander",
                        help="sheep herding mode(s), comma separated: wander, escape, away_from_goal, module:Class")
    parser.add_argument("--ratio", type=float, default=1.0, help="t_R / t_H")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sheep-spacing", type=float, default=0.3,
                        help="how far apart the sheep keep [m]; the planner's prediction uses the same")
    parser.add_argument("--real-time-factor", type=float, default=2.0, help="simulated seconds per wall second")
    parser.add_argument("--pose-rate", type=float, default=100.0, help="mocap rate [Hz]")
    parser.add_argument("--time-limit", type=float, default=600.0, help="give up after this much simulated time [s]")
    parser.add_argument("--sim-niceness", type=int, default=19,
                        help="niceness of the world, the sheep node and the bridges (0-19; the planner keeps the "
                             "demo's own): on a busy machine the simulation yields the CPU to the planner")
    parser.add_argument("--output", type=pathlib.Path, default=None,
                        help="output folder (default: output/demo-<map>-<time>)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--mocap-noise", type=float, default=0.0, help="position noise of the mocap [m, std]")
    parser.add_argument("--mocap-latency", type=float, default=0.0, help="delay of every pose [s]")
    parser.add_argument("--mocap-dropout", type=float, default=0.0, help="probability that a pose is lost")
    parser.add_argument("--mocap-fault", action="append", default=[], metavar="SUBJECT:KIND:START:END",
                        help="a scheduled mocap failure, KIND origin|nan|stop|jump (1 m off), times in simulated "
                             "seconds (repeatable), e.g. sheep_0:origin:20:23")
    parser.add_argument("--fail-herder", action="append", default=[], metavar="HERDER:T",
                        help="stop HERDER's bridge T simulated seconds into the mission (repeatable; "
                             "local bridges only), e.g. herder_3:60")
    parser.add_argument("--bridges", choices=("local", "external"), default="local",
                        help="start one mocap bridge per herder here, or use bridges running elsewhere")
    parser.add_argument("--discovery", choices=("localhost", "subnet"), default="localhost",
                        help="ROS_AUTOMATIC_DISCOVERY_RANGE: this machine only, or the local subnet")
    args = parser.parse_args(argv)
    if args.herders < 3 or args.sheep < 1:
        parser.error("need at least 3 herders and 1 sheep")
    if not args.sheep_spacing >= 0:
        parser.error("--sheep-spacing must be >= 0")
    if not (args.ratio > 0 and args.real_time_factor > 0 and args.pose_rate > 0 and args.time_limit > 0):
        parser.error("--ratio, --real-time-factor, --pose-rate and --time-limit must be > 0")
    herder_names, _ = default_names(args.herders, args.sheep)
    args.failures = []
    for spec in args.fail_herder:
        name, _, at = spec.rpartition(":")
        try:
            at = float(at)
        except ValueError:
            at = math.nan
        if name not in herder_names or not at > 0:
            parser.error(f"--fail-herder {spec!r}: want HERDER:T with HERDER one of {herder_names} and T > 0")
        args.failures.append((at, name))
    if args.failures and args.bridges != "local":
        parser.error("--fail-herder stops a bridge this command started: it needs --bridges local")
    args.failures.sort()
    if not 0 <= args.sim_niceness <= 19:
        parser.error("--sim-niceness must be in 0..19")
    if not (args.mocap_noise >= 0 and args.mocap_latency >= 0 and 0 <= args.mocap_dropout < 1):
        parser.error("--mocap-noise and --mocap-latency must be >= 0, --mocap-dropout in [0, 1)")
    return args


def free_domain_id():
    """A ROS_DOMAIN_ID (101..200) no other demo or test run here holds; held while we run."""
    for domain in random.sample(range(101, 201), 100):
        lock = open(pathlib.Path(tempfile.gettempdir()) / f"herding-ros-domain-{domain}.lock", "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, lock
        except OSError:
            lock.close()
    raise RuntimeError("no free ROS_DOMAIN_ID in 101..200")


def _executable(package: str, name: str) -> str:
    from ament_index_python.packages import get_package_prefix

    return str(pathlib.Path(get_package_prefix(package), "lib", package, name))


def _list(values) -> str:
    return "[" + ",".join(str(v) for v in values) + "]"


def _stop_with_parent() -> None:
    """In a node's process before it runs: SIGINT (a clean stop) when the demo dies, even
    by SIGKILL, so that no node is left running without it (Linux's PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGINT)
    except (OSError, AttributeError):
        pass      # not Linux: the demo's own stop() is all there is


def _before_node(niceness: int):
    """What a node's process does before it runs (in its new session): stop with the demo,
    then lower its priority by ``niceness``. With Linux's autogroups (each session one
    scheduling group) a process's own nice value orders it only within its session, so the
    session's group is niced as well (raising either back needs privileges)."""
    def prepare() -> None:
        _stop_with_parent()
        if niceness:
            os.nice(niceness)
            try:
                pathlib.Path("/proc/self/autogroup").write_text(f"{niceness}\n")
            except OSError:
                pass      # no autogroups here: the process's nice value is all there is
    return prepare


class Processes:
    def __init__(self, log_dir: pathlib.Path):
        self.log_dir = log_dir
        self.running: list[tuple[str, subprocess.Popen]] = []
        self.retired: set[str] = set()

    def start(self, name: str, argv: list[str], niceness: int = 0) -> None:
        log = open(self.log_dir / f"{name}.log", "wb")
        popen = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                 env=dict(os.environ, PYTHONUNBUFFERED="1"), start_new_session=True,
                                 preexec_fn=_before_node(niceness))
        self.running.append((name, popen))

    def dead(self) -> list[str]:
        """The processes that ended without being asked to."""
        return [f"{name} (exit {p.returncode})" for name, p in self.running
                if p.poll() is not None and name not in self.retired]

    def retire(self, name: str) -> None:
        """Stop one process (SIGINT, as Ctrl-C would) without waiting for it; not a death."""
        self.retired.add(name)
        for running_name, popen in self.running:
            if running_name == name and popen.poll() is None:
                popen.send_signal(signal.SIGINT)

    def stop(self) -> None:
        for _, popen in self.running:
            if popen.poll() is None:
                popen.send_signal(signal.SIGINT)
        deadline = time.monotonic() + 10
        for _, popen in self.running:
            try:
                popen.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(popen.pid, signal.SIGKILL)
                popen.wait(5)


def run(args) -> dict:
    # Ctrl-C (or SIGTERM) ends the mission like the time limit does: the nodes stop, and
    # the log, the figures and the summary of what was done are still written.
    stop_requested = catch_stop_signals()
    herding_map = map_from_spec(args.map)
    herder_names, sheep_names = default_names(args.herders, args.sheep)
    herders0, sheep0 = default_start(herding_map, args.herders, args.sheep)
    modes = args.modes.split(",")
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = args.output or pathlib.Path("output") / f"demo-{herding_map.name}-{stamp}"
    (out / "logs").mkdir(parents=True, exist_ok=True)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = args.discovery.upper()
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    os.environ.pop("ROS_STATIC_PEERS", None)
    lock = None
    if "ROS_DOMAIN_ID" not in os.environ or not os.environ["ROS_DOMAIN_ID"]:
        domain, lock = free_domain_id()
        os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ.setdefault("ROS_LOG_DIR", str(out / "logs" / "ros"))

    sim = ["-p", "use_sim_time:=true"]
    common = ["-p", f"herder_names:={_list(herder_names)}", "-p", f"sheep_names:={_list(sheep_names)}",
              "-p", f"map:={args.map}"]
    procs = Processes(out / "logs")
    # On the lab's setup the world is real and the planner has its computer to itself. Here
    # the simulation shares the cores with it; niced, it yields them while the planner
    # plans, and simulated time (everything follows the world's /clock) slows instead of
    # running on while the planner waits for a core. Its 10 s of planning CPU then costs
    # about 10 s of simulated time, as on a dedicated planning computer. (The recorder,
    # this process, keeps the priority of the session it was started from.)
    nice = args.sim_niceness
    procs.start("simulated_world", [_executable("herding_sheep_sim", "simulated_world"), "--ros-args", *common,
                                    "-p", f"herder_start:={_list(herders0.ravel().tolist())}",
                                    "-p", f"sheep_start:={_list(sheep0.ravel().tolist())}",
                                    "-p", f"rate:={args.pose_rate}", "-p", f"real_time_factor:={args.real_time_factor}",
                                    "-p", f"seed:={args.seed}", "-p", f"mocap_noise:={args.mocap_noise}",
                                    "-p", f"mocap_latency:={args.mocap_latency}",
                                    "-p", f"mocap_dropout:={args.mocap_dropout}",
                                    *(["-p", "mocap_faults:=[" + ",".join(f"'{f}'" for f in args.mocap_fault) + "]"]
                                      if args.mocap_fault else [])], niceness=nice)
    procs.start("sheep", [_executable("herding_sheep_sim", "sheep"), "--ros-args", *common, *sim,
                          "-p", f"modes:={_list(modes)}", "-p", f"seed:={args.seed}",
                          "-p", f"spacing:={args.sheep_spacing}"], niceness=nice)
    for name in herder_names if args.bridges == "local" else ():
        procs.start(f"bridge_{name}", [_executable("herding_bridge", "mocap_bridge"), "--ros-args",
                                       "-r", f"__ns:=/{name}", *sim, "-p", f"robot_names:=[{name}]"], niceness=nice)
    procs.start("planner", [_executable("herding_planner", "planner"), "--ros-args", *common, *sim,
                            "-p", "autostart:=false", "-p", f"repulsion_ratio:={args.ratio}",
                            "-p", f"seed:={args.seed}", "-p", f"sheep_spacing:={args.sheep_spacing}"])
    writer = MissionLogWriter(out / "mission.jsonl")
    writer.write({"type": "meta", "t": 0.0, "map": herding_map.name, "map_spec": args.map,
                  "herders": herder_names, "sheep": sheep_names, "modes": modes, "ratio": args.ratio,
                  "seed": args.seed, "goal": list(herding_map.goal.exterior.coords)})
    started = time.monotonic()
    try:
        result = _mission(args, herder_names, sheep_names, writer, procs, herding_map, stop_requested)
    finally:
        writer.close()
        procs.stop()
        if lock is not None:
            lock.close()
    wall = time.monotonic() - started
    log = read_mission_log(out / "mission.jsonl")
    check = check_escapes(log)
    trajectory_figure(log, herding_map, out / "trajectories.png")
    p_max_figure(log, out / "p_max.png")
    summary = dict(result, wall_time=round(wall, 1), escapes=check.escapes, escape_instants=check.escape_instants,
                   escaped_sheep=list(check.escaped_sheep), checked_records=check.records_checked,
                   logged_min_margin=finite_or_none(check.min_margin), logged_max_p=check.max_p,
                   output=str(out), stopped_by_signal=stop_requested[0] if stop_requested else None)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _mission(args, herder_names, sheep_names, writer, procs, herding_map, stop_requested) -> dict:
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from geometry_msgs.msg import Point32, PoseStamped
    from herding_msgs.action import Herd
    from herding_msgs.msg import CageStatus, Phase, TeamWaypoints
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy, qos_profile_sensor_data

    # The planner's QoS, with a deep reader queue: phase changes come in bursts (a failure,
    # then re-forming) and the log must have every one of them.
    plan_qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)    # the demo's own handlers stay
    node = rclpy.create_node("mission_recorder", parameter_overrides=[Parameter("use_sim_time", value=True)])
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    names = herder_names + sheep_names
    latest: dict[str, list] = {}
    now = lambda: node.get_clock().now().nanoseconds * 1e-9  # noqa: E731
    state = {"phase": 0, "reason": "", "feedback": None}

    # The log keeps each subject's last pose that passes the planner's own validity rules
    # (no NaN, no occlusion at the origin, no unconfirmed jump), so that a mocap glitch is
    # not mistaken for an escape.
    valid = SubjectPoses(names, timeout=1.0)

    def on_pose(name, msg):
        valid.offer_msg(name, msg)
        kept = valid.last_kept(name)
        if kept is not None:
            latest[name] = list(kept)

    def on_phase(msg):
        if msg.step != state.get("step"):
            state.update(step=msg.step, phase=msg.phase, reason=msg.reason)
            writer.write({"type": "phase", "t": now(), "phase": msg.phase, "name": PHASES[msg.phase],
                          "step": msg.step, "duration": msg.duration, "reason": msg.reason})

    def on_waypoints(msg):
        writer.write({"type": "waypoints", "t": now(), "step": msg.step,
                      "targets": [[p.x, p.y] for p in msg.targets]})

    def on_cage(msg):
        writer.write({"type": "cage", "t": now(), "all_caged": msg.all_caged,
                      "min_margin": finite_or_none(msg.min_margin), "p_max": finite_or_none(msg.p_max),
                      "sheep": [{"name": s.sheep_name, "caged": s.caged, "chain": list(s.chain),
                                 "margin": finite_or_none(s.margin)} for s in msg.sheep]})
        state["cage"] = msg

    def record():
        writer.write({"type": "poses", "t": now(), "herders": [latest.get(n) for n in herder_names],
                      "sheep": [latest.get(n) for n in sheep_names]})

    for name in names:
        node.create_subscription(PoseStamped, f"/vicon/{name}/{name}", lambda m, n=name: on_pose(n, m),
                                 qos_profile_sensor_data, **NO_EVENTS_SUB)
    node.create_subscription(Phase, "/herding/phase", on_phase, plan_qos)
    node.create_subscription(TeamWaypoints, "/herding/waypoints", on_waypoints, plan_qos)
    node.create_subscription(CageStatus, "/herding/cage_status", on_cage, 10)
    node.create_timer(0.1, record)
    client = ActionClient(node, Herd, "/herding/herd")
    result: dict = {"success": False, "reason": ""}

    def stopped_by() -> str:
        return f"stopped by {signal.Signals(stop_requested[0]).name}" if stop_requested else ""

    def spin_starting():
        executor.spin_once(timeout_sec=0.05)
        if stop_requested:
            raise RuntimeError(f"{stopped_by()} while starting")

    try:
        deadline = time.monotonic() + 120
        while not client.wait_for_server(timeout_sec=0.5):
            spin_starting()
            if procs.dead():
                raise RuntimeError(f"node(s) exited during start-up: {procs.dead()}; see their logs")
            if time.monotonic() > deadline:
                raise RuntimeError("the planner's herding action did not appear within 120 s")
        while len(latest) < len(names):     # every subject seen: the world runs
            spin_starting()
            if time.monotonic() > deadline:
                raise RuntimeError(f"no poses of {sorted(set(names) - set(latest))} within 120 s")
        missing = herder_names
        while missing:                        # every herder's bridge is up
            spin_starting()
            missing = [n for n in herder_names if node.count_publishers(f"/{n}/cmd_vel") == 0]
            if time.monotonic() > deadline:
                raise RuntimeError(f"no mocap bridge for {missing} within 120 s")
        # The planner answers on a writer that must have discovered our reader first: on a
        # busy machine that can take longer than the middleware waits, and the answer is
        # lost (a campaign mission hung here for 18 min while the planner herded to the end).
        # So give discovery a moment, and do not wait for the answer forever.
        settle = time.monotonic() + GOAL_SETTLE
        while time.monotonic() < settle:
            spin_starting()
        goal = Herd.Goal()
        goal.goal_region.points = [Point32(x=float(x), y=float(y)) for x, y in herding_map.goal.exterior.coords[:-1]]
        sent = client.send_goal_async(goal, feedback_callback=lambda fb: state.update(feedback=fb.feedback))
        answer_by = time.monotonic() + GOAL_ANSWER_TIMEOUT
        while not sent.done():
            spin_starting()
            if time.monotonic() > answer_by:
                raise RuntimeError(f"the planner did not answer the herding request within {GOAL_ANSWER_TIMEOUT:g} s "
                                   f"(a lost DDS response?); phase now {PHASES[state['phase']]}: see its log")
        handle = sent.result()
        if not handle.accepted:
            raise RuntimeError("the planner refused the herding request")
        got = handle.get_result_async()
        t_start, last_print = now(), 0.0
        failures = list(args.failures)
        while not got.done():
            executor.spin_once(timeout_sec=0.05)
            while failures and now() - t_start >= failures[0][0]:
                _, name = failures.pop(0)
                procs.retire(f"bridge_{name}")
                writer.write({"type": "fault", "t": now(), "subject": name, "what": "bridge stopped"})
                if not args.quiet:
                    print(f"[t={now() - t_start:6.1f} s] {name}: bridge stopped (--fail-herder)", flush=True)
            if procs.dead():
                result["reason"] = f"node(s) died: {procs.dead()}"
                break
            stop = (f"time limit of {args.time_limit} s of simulated time reached"
                    if now() - t_start > args.time_limit else stopped_by())
            if stop:
                result["reason"] = stop
                handle.cancel_goal_async()
                end = time.monotonic() + 10
                while not got.done() and time.monotonic() < end:
                    executor.spin_once(timeout_sec=0.05)
                break
            if not args.quiet and time.monotonic() - last_print > 2.0:
                last_print = time.monotonic()
                fb = state["feedback"]
                progress = f"step {fb.step}/{fb.total_steps}" if fb else ""
                cage = state.get("cage")
                margin = f"margin {cage.min_margin:.3f} m, P_max {cage.p_max:.3f}" if cage else ""
                print(f"[t={now() - t_start:6.1f} s] {PHASES[state['phase']]:<9} {progress:<14} {margin}  "
                      f"{state['reason']}", flush=True)
        if got.done():
            r = got.result().result
            result = {"success": bool(r.success), "reason": r.reason, "steps": int(r.steps),
                      "replans": int(r.replans), "min_margin": r.min_margin, "p_max": r.p_max,
                      "simulated_time": round(r.elapsed, 2)}
            if stop_requested:
                result["reason"] = stopped_by()
            # The planner sends its last phase flag (DONE, or HOLDING with the reason) before
            # the action's result, but on another DDS writer: the result can come first.
            final = PHASES.index("DONE") if r.success else PHASES.index("HOLDING")
            end = time.monotonic() + 2.0
            while state["phase"] != final and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.05)
        record()
        writer.write(dict({"type": "result", "t": now()}, **result))
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return result


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        summary = run(args)
    except (RuntimeError, ValueError) as exc:
        print(f"herding_demo: {exc}", file=sys.stderr)
        return 1
    print()
    verdict = "SUCCESS" if summary["success"] and summary["escapes"] == 0 else "FAILED"
    print(f"{'STOPPED' if summary['stopped_by_signal'] else verdict}"
          f"{': ' + summary['reason'] if summary.get('reason') else ''}")
    rows = [("simulated time", f"{summary.get('simulated_time', float('nan'))} s"),
            ("wall time", f"{summary['wall_time']} s"), ("herding steps", summary.get("steps")),
            ("re-plans", summary.get("replans")),
            ("smallest cage margin", f"{summary.get('min_margin', float('nan')):.3f} m"),
            ("largest P_max", f"{summary.get('p_max', float('nan')):.3f}"),
            ("escapes (checked from the log)", summary["escapes"]), ("output", summary["output"])]
    for label, value in rows:
        print(f"  {label:<32} {value}")
    if summary["stopped_by_signal"]:
        return 128 + summary["stopped_by_signal"]     # as the shell reports a process stopped by it
    return 0 if verdict == "SUCCESS" else 1


if __name__ == "__main__":
    sys.exit(main())
