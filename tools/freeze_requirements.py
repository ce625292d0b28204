#!/usr/bin/env python3
"""
Write requirements.txt: every distribution in this environment, pinned.

Run it with the interpreter of a fresh venv in which `pip install -r requirements.in`
was run. The ROS wheels carry the egg-info of the Python packages inside them
(rclpy, action_msgs, ...); pip lists those too, but they are no distributions of
their own and cannot be installed by name, so they are left out.
"""

import importlib.metadata
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main() -> int:
    embedded = {
        dist.metadata['Name'].lower().replace('_', '-')
        for dist in importlib.metadata.distributions()
        if str(getattr(dist, '_path', '')).endswith('.egg-info')
    }
    frozen = subprocess.run(
        [sys.executable, '-m', 'pip', 'freeze', '--all'],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.splitlines()
    pins = [
        line
        for line in frozen
        if line.split('==')[0].lower().replace('_', '-') not in embedded | {'pip', 'wheel'}
    ]
    header = (
        '# Pinned from requirements.in by tools/freeze_requirements.py; do not edit by hand.\n'
    )
    (ROOT / 'requirements.txt').write_text(header + '\n'.join(pins) + '\n')
    print(f'requirements.txt: {len(pins)} pins ({len(embedded)} embedded egg-infos left out)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
