"""
The nodes of the closed-loop simulation and their parameters.

The demo's options on top of ``config/simulation.yaml``, the file that ``simulation.launch.xml``
starts the same nodes with. With the default options both start the same set of nodes with the same
parameters (tests/test_launch_files.py). The launch file gives each node a process; the demo runs
the planner in one and the simulation's stand-ins together in another (simulation_host.py), with
their options in a parameter file of its own (:func:`write_host_parameters`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import pathlib

from herding_common.topics import bridge_node_name
from herding_sheep_sim.scenario import default_names
import yaml

PARAMS_FILE = 'config/simulation.yaml'
HOSTED = {
    ('herding_sheep_sim', 'simulated_world'),
    ('herding_sheep_sim', 'sheep'),
    ('herding_bridge', 'mocap_bridge'),
}


@dataclass(frozen=True)
class NodeLaunch:
    """
    One node process.

    ``ros2 run package executable`` named ``node_name`` in ``namespace``, with the simulation's
    parameter file and ``overrides`` on top of it.
    """

    name: str  # of the process and its log file (when it runs alone)
    package: str
    executable: str
    node_name: str
    namespace: str = ''
    overrides: dict = field(default_factory=dict)
    herder: str = ''  # the herder a mocap bridge drives

    def ros_arguments(self, params_file: str) -> list[str]:
        args = ['--ros-args', '-r', f'__node:={self.node_name}']
        if self.namespace:
            args += ['-r', f'__ns:=/{self.namespace}']
        args += ['--params-file', params_file]
        for name, value in self.overrides.items():
            args += ['-p', f'{name}:={parameter_value(value)}']
        return args

    @property
    def full_name(self) -> str:
        return f'/{self.namespace}/{self.node_name}' if self.namespace else f'/{self.node_name}'

    @property
    def hosted(self) -> bool:
        """One of the simulation's stand-ins, which simulation_host.py runs together."""
        return (self.package, self.executable) in HOSTED


def write_host_parameters(nodes: list[NodeLaunch], path: pathlib.Path) -> list[str]:
    """
    Return the hosted ``nodes``' overrides as a parameter file at ``path`` (by full node name).

    simulation_host's arguments for them, on top of the simulation's parameter file.
    """
    hosted = [n for n in nodes if n.hosted]
    sections = {n.full_name: {'ros__parameters': dict(n.overrides)} for n in hosted if n.overrides}
    # Through JSON: nodes share value objects (the name lists), and rcl's parser refuses
    # the YAML aliases that would make of them.
    path.write_text(
        yaml.safe_dump(json.loads(json.dumps(sections)), default_flow_style=None, sort_keys=False)
    )
    bridges = [n.herder for n in hosted if n.herder]
    return [
        f'--bridges={",".join(bridges)}',
        '--ros-args',
        '--params-file',
        params_file(),
        '--params-file',
        str(path),
    ]


def parameter_value(value) -> str:
    """
    Return a value as ``-p name:=value`` takes it (YAML).

    Strings are quoted so that a plug-in mode such as ``mypkg:MyBehaviour`` (a colon in a flow
    list) stays one string.
    """
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(parameter_value(v) for v in value) + ']'
    return repr(float(value)) if isinstance(value, float) else str(value)


def params_file() -> str:
    from ament_index_python.packages import get_package_share_directory

    return str(pathlib.Path(get_package_share_directory('herding_bringup'), PARAMS_FILE))


def simulation_nodes(args, local_bridges: bool = True) -> list[NodeLaunch]:
    """Return the simulation's nodes for the demo's options ``args`` (its argparse namespace)."""
    herder_names, sheep_names = default_names(args.herders, args.sheep)
    common = {'map': args.map, 'herder_names': herder_names, 'sheep_names': sheep_names}
    world = dict(
        common,
        rate=float(args.pose_rate),
        real_time_factor=float(args.real_time_factor),
        seed=int(args.seed),
        mocap_noise=float(args.mocap_noise),
        mocap_latency=float(args.mocap_latency),
        mocap_dropout=float(args.mocap_dropout),
    )
    if args.mocap_fault:
        world['mocap_faults'] = list(args.mocap_fault)
    nodes = [
        NodeLaunch(
            'simulated_world',
            'herding_sheep_sim',
            'simulated_world',
            'simulated_world',
            overrides=world,
        ),
        NodeLaunch(
            'sheep',
            'herding_sheep_sim',
            'sheep',
            'sheep',
            overrides=dict(
                common,
                modes=args.modes.split(','),
                seed=int(args.seed),
                spacing=float(args.sheep_spacing),
            ),
        ),
    ]
    if local_bridges:
        nodes += [
            NodeLaunch(
                f'bridge_{name}',
                'herding_bridge',
                'mocap_bridge',
                bridge_node_name(name),
                overrides={'use_sim_time': True, 'robot_names': [name]},
                herder=name,
            )
            for name in herder_names
        ]
    nodes.append(
        NodeLaunch(
            'planner',
            'herding_planner',
            'planner',
            'herding_planner',
            overrides=dict(
                common,
                autostart=False,
                repulsion_ratio=float(args.ratio),
                seed=int(args.seed if args.planner_seed is None else args.planner_seed),
                sheep_spacing=float(args.sheep_spacing),
            ),
        )
    )
    return nodes
