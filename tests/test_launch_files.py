"""
The launch files (XML, so that they can be read here without ``launch``, which the wheels lack).

Every package, executable, parameter file and parameter they name exists and is declared by that
node, and simulation.launch.xml starts the same nodes with the same parameters as the demo with its
default options.
"""

import importlib
import pathlib
import re
import xml.etree.ElementTree as ET

from ament_index_python.packages import (
    get_package_prefix,
    get_package_share_directory,
    PackageNotFoundError,
)
from herding_bringup import mission_demo
from herding_bringup.simulation import params_file, simulation_nodes
import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
LAUNCH_FILES = sorted(ROOT.glob('src/*/launch/*.launch.xml'))
# Where each node's parameter table is (the node declares exactly these, plus use_sim_time).
TABLES = {
    ('herding_planner', 'planner'): 'herding_planner.node.planner_params',
    ('herding_bridge', 'mocap_bridge'): 'herding_bridge.bridge_node',
    ('herding_sheep_sim', 'sheep'): 'herding_sheep_sim.sheep_node',
    ('herding_sheep_sim', 'simulated_world'): 'herding_sheep_sim.world_node',
}
EXTERNAL = {'rviz2'}  # packages of a full ROS install, declared in herding_bringup's package.xml


def substitute(text: str, variables: dict) -> str:
    text = re.sub(
        r'\$\(find-pkg-share ([\w]+)\)', lambda m: get_package_share_directory(m.group(1)), text
    )
    return re.sub(r'\$\(var ([\w]+)\)', lambda m: variables[m.group(1)], text)


def launched_nodes(path: pathlib.Path) -> list[dict]:
    """
    Each <node> of a launch file.

    package, executable, namespace, name and its parameters (files first, then the inline
    values), with the args at their defaults.
    """
    variables, nodes = {}, []
    for element in ET.parse(path).getroot():
        if element.tag == 'arg':
            variables[element.get('name')] = element.get('default', '')
        elif element.tag == 'let':
            variables[element.get('name')] = substitute(element.get('value'), variables)
        elif element.tag == 'node':
            node = {
                'package': element.get('pkg'),
                'executable': element.get('exec'),
                'namespace': substitute(element.get('namespace', ''), variables).strip('/'),
                'name': substitute(element.get('name', ''), variables),
                'files': [],
                'inline': {},
            }
            for param in element.findall('param'):
                if param.get('from'):
                    node['files'].append(substitute(param.get('from'), variables))
                else:
                    node['inline'][param.get('name')] = yaml.safe_load(
                        substitute(param.get('value'), variables)
                    )
            nodes.append(node)
    return nodes


def file_parameters(path: str, name: str, namespace: str) -> dict:
    """Return what a --params-file gives the node ``/<namespace>/<name>`` (or /**/ keys)."""
    fqn = f'/{namespace}/{name}' if namespace else f'/{name}'
    values = {}
    for key, section in yaml.safe_load(pathlib.Path(path).read_text()).items():
        pattern = (
            '^'
            + re.escape(key if key.startswith('/') else '/' + key).replace(r'/\*\*', '(/.*)?')
            + '$'
        )
        if key == '/**' or re.match(pattern, fqn):
            values.update(section['ros__parameters'])
    return values


def effective(node: dict) -> dict:
    values = {}
    for path in node['files']:
        values.update(file_parameters(path, node['name'], node['namespace']))
    values.update(node['inline'])
    return values


def test_there_are_launch_files_for_the_simulation_the_workstation_and_a_bridge():
    assert {p.name for p in LAUNCH_FILES} >= {
        'simulation.launch.xml',
        'workstation.launch.xml',
        'bridge.launch.xml',
    }


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_every_node_parameter_file_and_parameter_exists(path):
    bringup = ET.parse(ROOT / 'src/herding_bringup/package.xml').getroot()
    declared_externals = {e.text for e in bringup.iter('exec_depend')}
    for node in launched_nodes(path):
        if node['package'] in EXTERNAL:
            assert node['package'] in declared_externals
            continue
        try:
            prefix = get_package_prefix(node['package'])
        except PackageNotFoundError:
            pytest.fail(f'{path.name}: no package {node["package"]}')
        assert pathlib.Path(prefix, 'lib', node['package'], node['executable']).is_file(), node
        for file in node['files']:
            assert pathlib.Path(file).is_file(), f'{path.name}: no parameter file {file}'
        table = importlib.import_module(TABLES[node['package'], node['executable']]).PARAMETERS
        known = {spec.name for spec in table} | {'use_sim_time'}
        unknown = set(effective(node)) - known
        assert not unknown, (
            f'{path.name}: {node["package"]} {node["executable"]} declares no {sorted(unknown)}'
        )


def test_the_simulation_launch_file_starts_what_the_demo_starts():
    launch = {
        (n['package'], n['executable'], n['namespace'], n['name']): effective(n)
        for n in launched_nodes(ROOT / 'src/herding_bringup/launch/simulation.launch.xml')
    }
    demo = {}
    for node in simulation_nodes(mission_demo.parse_args([])):
        values = file_parameters(params_file(), node.node_name, node.namespace)
        values.update(node.overrides)
        demo[node.package, node.executable, node.namespace, node.node_name] = values
    assert launch.keys() == demo.keys()
    for key in demo:
        assert launch[key] == demo[key], key


def test_the_launch_files_are_installed():
    for path in LAUNCH_FILES:
        package = path.parts[-3]
        assert pathlib.Path(get_package_share_directory(package), 'launch', path.name).is_file()


def test_a_planner_seed_of_its_own_seeds_the_planner_and_leaves_the_sheep_theirs():
    nodes = {
        n.name: n.overrides
        for n in simulation_nodes(mission_demo.parse_args(['--seed', '4', '--planner-seed', '0']))
    }
    assert nodes['planner']['seed'] == 0
    assert nodes['sheep']['seed'] == 4 and nodes['simulated_world']['seed'] == 4
    default = {
        n.name: n.overrides for n in simulation_nodes(mission_demo.parse_args(['--seed', '4']))
    }
    assert default['planner']['seed'] == 4
