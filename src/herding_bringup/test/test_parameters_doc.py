"""docs/parameters.md is what tools/parameters_doc.py makes from the nodes' parameter tables."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_the_committed_parameter_reference_is_up_to_date():
    result = subprocess.run(
        [sys.executable, str(ROOT / 'tools' / 'parameters_doc.py'), '--check'],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr


def test_it_lists_every_node_parameter():
    from herding_bridge import bridge_node
    from herding_planner.node import planner_params

    text = (ROOT / 'docs' / 'parameters.md').read_text()
    for spec in planner_params.PARAMETERS + bridge_node.PARAMETERS:
        assert f'| `{spec.name}` |' in text
