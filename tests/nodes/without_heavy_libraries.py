"""
Run a node executable in a process where the workstation-only libraries cannot be imported.

Usage: python without_heavy_libraries.py <executable> [args...]

A Raspberry Pi herder has rclpy, the message packages and numpy, nothing else of
ours: an import of gudhi, shapely, scipy, matplotlib or our planner/simulator
packages fails here as it would there.
"""

import importlib.abc
import runpy
import sys

BLOCKED = (
    'gudhi',
    'shapely',
    'scipy',
    'matplotlib',
    'herding_planner',
    'herding_sheep_sim',
    'herding_bringup',
)


class Blocker(importlib.abc.MetaPathFinder):
    """Refuse to import the workstation-only libraries."""

    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ModuleNotFoundError(
                f'No module named {name!r} (not installed on a herder)', name=name
            )
        return None


sys.meta_path.insert(0, Blocker())
for name in list(sys.modules):
    if name.split('.')[0] in BLOCKED:
        del sys.modules[name]
executable = sys.argv[1]
sys.argv = sys.argv[1:]
runpy.run_path(executable, run_name='__main__')
