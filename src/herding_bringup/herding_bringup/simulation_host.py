"""The simulation's stand-ins in one process: the simulated world, the sheep node and the
local mocap bridges, each its own node (a bridge in its herder's namespace, as on the
robots) on one executor. They stand in for machines of their own; on a workstation one
DDS participant and one interpreter instead of eight took 75 % of a core for the default
demo instead of about 125 % (docs/results/closed_loop_speed.md).

    simulation_host [--bridges herder_0,herder_1,...] --ros-args --params-file FILE ...

Parameters come from the parameter files, by each node's full name (``/simulated_world``,
``/sheep``, ``/<herder>/mocap_bridge``; simulation.py writes them). A bridge that is to
fail during a mission (the demo's ``--fail-herder``) runs in a process of its own, so that
it dies as a robot's would (with a bridge node destroyed inside this process, its herder was
still seen moving afterwards in 2 of 3 runs; the cause was not found).

The world is the clock; the other nodes follow it (``use_sim_time`` in their parameters).
"""
from __future__ import annotations

import argparse
import sys

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.utilities import remove_ros_args

from herding_bridge.bridge_node import MocapBridge
from herding_common.node_runner import catch_stop_signals, lightest_executor, stop_executor
from herding_sheep_sim.sheep_node import SheepNode
from herding_sheep_sim.world_node import SimulatedWorld


class SimulationHost:
    """The nodes of the simulation."""

    def __init__(self, bridge_names: list[str]):
        self.nodes: list[Node] = [SimulatedWorld(), SheepNode()]
        self.bridges = [MocapBridge(namespace=name) for name in bridge_names]

    def all_nodes(self) -> list[Node]:
        return [*self.nodes, *self.bridges]

    def destroy(self) -> None:
        # The bridges first: their last zero goes out while the world still runs.
        for node in [*self.bridges, *reversed(self.nodes)]:
            node.destroy_node()


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="simulation_host", description=__doc__.split("\n\n")[0])
    parser.add_argument("--bridges", default="", help="herders whose bridges run here, comma separated")
    return parser.parse_args(argv)


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    options = parse_args(remove_ros_args(argv)[1:])
    bridge_names = [name for name in options.bridges.split(",") if name]
    stop_requested = catch_stop_signals()
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    host = executor = None
    try:
        host = SimulationHost(bridge_names)
        executor = lightest_executor()
        for node in host.all_nodes():
            executor.add_node(node)
        never = Future()     # spins in the executor's own loop, back here every 0.1 s
        while not stop_requested and rclpy.ok():
            executor.spin_until_future_complete(never, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:     # a node's parameters or map are unusable: the message names it
        print(f"simulation_host: cannot start: {exc}", file=sys.stderr)
        return 2
    finally:
        if executor is not None:
            stop_executor(executor, timeout_sec=1.0)
        if host is not None:
            host.destroy()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
