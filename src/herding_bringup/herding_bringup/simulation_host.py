"""
The simulation's stand-ins in one process.

The simulated world, the sheep node and the local mocap bridges, each its own node
(``mocap_bridge_<herder>``, as on the robots) on one executor. They stand in for machines of their
own; on a workstation one DDS participant and one interpreter instead of eight took 75 % of a core
for the default demo instead of about 125 % (docs/results/closed_loop_speed.md).

    simulation_host [--bridges herder_0,herder_1,...] --ros-args --params-file FILE ...

Parameters come from the parameter files, by each node's full name (``/simulated_world``,
``/sheep``, ``/mocap_bridge_<herder>``; simulation.py writes them). A bridge that is to
fail during a mission (the demo's ``--fail-herder``) runs in a process of its own, so that
it dies as a robot's would (with a bridge node destroyed inside this process, its herder was
still seen moving afterwards in 2 of 3 runs; the cause was not found).

The world is the clock; the other nodes follow it (``use_sim_time`` in their parameters).
"""

from __future__ import annotations

import argparse
import sys

from herding_bridge.bridge_node import MocapBridge
from herding_common.node_runner import run_nodes, spin_in_executor_loop
from herding_common.topics import bridge_node_name
from herding_sheep_sim.sheep_node import SheepNode
from herding_sheep_sim.world_node import SimulatedWorld
from rclpy.node import Node
from rclpy.utilities import remove_ros_args


class SimulationHost:
    """The nodes of the simulation."""

    def __init__(self, bridge_names: list[str]):
        self.nodes: list[Node] = [SimulatedWorld(), SheepNode()]
        self.bridges = [MocapBridge(bridge_node_name(name)) for name in bridge_names]

    def all_nodes(self) -> list[Node]:
        # Destroyed in reverse: the bridges first, their last zero out while the world still runs.
        return [*self.nodes, *self.bridges]


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='simulation_host', description=__doc__.strip().split('\n\n')[0]
    )
    parser.add_argument(
        '--bridges', default='', help='herders whose bridges run here, comma separated'
    )
    return parser.parse_args(argv)


def main(args=None) -> int:
    argv = sys.argv if args is None else args
    options = parse_args(remove_ros_args(argv)[1:])
    bridge_names = [name for name in options.bridges.split(',') if name]
    return run_nodes(
        lambda: SimulationHost(bridge_names).all_nodes(),
        'simulation_host',
        argv,
        spin=spin_in_executor_loop,
    )


if __name__ == '__main__':
    sys.exit(main())
