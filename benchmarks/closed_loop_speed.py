"""
How fast the closed loop runs: the demo, timed, with the CPU each of its processes took.

    scripts/run_benchmark.sh closed_loop_speed [DEMO OPTIONS ...]

Runs ``herding_demo`` (its default mission unless options say otherwise) and samples, once a
second, the CPU time of every process it started (``/proc/<pid>/stat``). Prints the
mission's simulated and wall time, the real-time factor reached, the herding steps and
re-plans, and per process its share of one core over the mission. Linux only.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

from herding_bringup.node_processes import executable

TICKS = os.sysconf('SC_CLK_TCK')


def _descendants(pid: int) -> list[int]:
    children: dict[int, list[int]] = {}
    for stat in pathlib.Path('/proc').glob('[0-9]*/stat'):
        try:
            parent = int(stat.read_text().rsplit(')', 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        children.setdefault(parent, []).append(int(stat.parent.name))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def _cpu_and_name(pid: int) -> tuple[float, str] | None:
    try:
        fields = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        argv = pathlib.Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
    except OSError:
        return None
    words = [a.decode() for a in argv if a]
    # The node's script (python path/to/planner ...), else the command itself.
    script = next((w for w in words[1:] if not w.startswith('-')), words[0] if words else '?')
    name = pathlib.Path(script).name if '/' in script else ' '.join(words)[:40]
    return (int(fields[11]) + int(fields[12])) / TICKS, name


def main(argv: list[str]) -> int:
    out = pathlib.Path(tempfile.mkdtemp(prefix='closed-loop-speed-'))
    command = [
        executable('herding_bringup', 'herding_demo'),
        '--quiet',
        '--output',
        str(out / 'mission'),
        *argv,
    ]
    print('running:', ' '.join(command), flush=True)
    started = time.monotonic()
    run = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    cpu: dict[int, tuple[float, str]] = {}
    while run.poll() is None:
        for pid in [run.pid, *_descendants(run.pid)]:
            sample = _cpu_and_name(pid)
            if sample is not None:
                cpu[pid] = sample
        time.sleep(1.0)
    wall = time.monotonic() - started
    print(run.stdout.read())
    summary_file = out / 'mission' / 'summary.json'
    if not summary_file.exists():
        print('no summary: the demo failed before its mission', file=sys.stderr)
        return 1
    summary = json.loads(summary_file.read_text())
    simulated = summary.get('simulated_time') or 0.0
    print(
        f'mission: {"SUCCESS" if summary["success"] else "FAILED"}, {summary.get("steps")} '
        f'herding steps, {summary.get("replans")} re-plans, escapes {summary["escapes"]} '
        f'({summary["escapes_judged_on"]})'
    )
    print(
        f'simulated time {simulated:.1f} s, demo wall time {summary["wall_time"]:.1f} s '
        f'(command {wall:.1f} s), real-time factor {simulated / summary["wall_time"]:.2f}'
    )
    print("CPU over the command's wall time, share of one core:")
    for _, (seconds, name) in sorted(cpu.items(), key=lambda item: -item[1][0]):
        print(f'  {name:<24} {100 * seconds / wall:5.1f} %')
    return 0 if summary['success'] and summary['escapes'] == 0 else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
