"""
Every package's package.xml names what its code imports, and its LICENSE matches.

So rosdep installs it on a full ROS 2 install; and nothing of ours it does not use is named.
"""

import ast
import pathlib
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYTHON_PACKAGES = sorted(p.parent.name for p in ROOT.glob('src/*/setup.py'))
# rosdep keys of the third-party Python modules we import (Ubuntu 24.04's python3-* packages;
# gudhi has none there: the README's pip step installs it).
ROSDEP_KEYS = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'shapely': 'python3-shapely',
    'gudhi': 'python3-gudhi',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'numba': 'python3-numba',
}
ROS_PACKAGES = {
    'rclpy',
    'std_msgs',
    'geometry_msgs',
    'visualization_msgs',
    'rosgraph_msgs',
    'builtin_interfaces',
    'rcl_interfaces',
    'ament_index_python',
    'diagnostic_msgs',
    'herding_msgs',
    'herding_common',
    'herding_planner',
    'herding_sheep_sim',
    'herding_bridge',
    'herding_bringup',
}


def imported_top_levels(package: str) -> set[str]:
    names = set()
    for path in (ROOT / 'src' / package / package).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {alias.name.split('.')[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split('.')[0])
    return names


def required_keys(package: str) -> set[str]:
    keys = set()
    for name in imported_top_levels(package) - {package}:
        if name in ROSDEP_KEYS:
            keys.add(ROSDEP_KEYS[name])
        elif name in ROS_PACKAGES:
            keys.add(name)
        else:
            assert name in sys.stdlib_module_names, (
                f'{package} imports {name!r}: add its rosdep key here'
            )
    return keys


def declared(package: str, *kinds: str) -> set[str]:
    root = ET.parse(ROOT / 'src' / package / 'package.xml').getroot()
    return {e.text.strip() for kind in kinds for e in root.iter(kind)}


@pytest.mark.parametrize('package', PYTHON_PACKAGES)
def test_package_xml_lists_every_package_the_code_imports(package):
    missing = (required_keys(package) | started_packages(package)) - declared(
        package, 'depend', 'exec_depend'
    )
    assert not missing, f'{package}/package.xml lacks {sorted(missing)}'


def started_packages(package: str) -> set[str]:
    """
    Return the packages whose nodes this one starts.

    Named in its launch files, or as a string in its code (the demo starts the bridges'
    executables without importing them).
    """
    names = {
        e.get('pkg')
        for path in (ROOT / 'src' / package).glob('launch/*.xml')
        for e in ET.parse(path).getroot().iter('node')
    }
    for path in (ROOT / 'src' / package / package).rglob('*.py'):
        names |= {
            n.value
            for n in ast.walk(ast.parse(path.read_text()))
            if isinstance(n, ast.Constant) and n.value in ROS_PACKAGES
        }
    return names - {package}


@pytest.mark.parametrize('package', PYTHON_PACKAGES)
def test_package_xml_names_no_workspace_package_the_code_does_not_use(package):
    ours = {p for p in declared(package, 'depend', 'exec_depend') if p.startswith('herding_')}
    unused = ours - required_keys(package) - started_packages(package)
    assert not unused, (
        f'{package}/package.xml depends on {sorted(unused)}, which its code never imports'
    )


@pytest.mark.parametrize('package', sorted(p.parent.name for p in ROOT.glob('src/*/package.xml')))
def test_every_package_has_the_license_its_manifest_names(package):
    assert declared(package, 'license') == {'Apache-2.0'}
    text = (ROOT / 'src' / package / 'LICENSE').read_text()
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    assert (ROOT / 'LICENSE').read_text() == text
