"""How every herding node process runs, shared by the packages that depend on
herding_planner: herding_bridge.node_spin.run_node, with an unusable map file refused
like a bad parameter (exit code 2 and the problem named).
"""
from __future__ import annotations

from herding_bridge import node_spin

from .maps import MapError


def run_node(factory, label: str, args=None, executor_factory=None) -> int:
    return node_spin.run_node(factory, label, args, executor_factory, refused=(ValueError, MapError))
