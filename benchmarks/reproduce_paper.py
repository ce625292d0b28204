#!/usr/bin/env python3
"""
Reproduce the paper's experiments in one command: every table and figure into a report.

    scripts/run_benchmark.sh reproduce_paper [--quick] [--only STUDY ...]
        [--output output/reproduce_paper] [--report-dir DIR] [--resume]
        [--workers N | --scheduler ADDRESS]

Studies (paper_studies.py): tables, table1, fig9, fig11, fig12, fig13_14, fig15, and in
the closed loop fig9_closed_loop, fig13_14_closed_loop and fig15_closed_loop (the demo over
DDS, one mission per two cores: 180, 5 and 10 missions at full size, most of a day here; one
each with --quick).

Runs the studies of paper_studies.py through the Dask engine (campaign_engine.py), each
into its own results file under ``--output`` (``--resume`` runs only what a file lacks, so
a stopped reproduction goes on where it stopped), then writes ``README.md`` and the
figures (PNG) into ``--report-dir``: our numbers beside the paper's, with the command,
commit, machine, sizes and wall time of each study. The report holds every study with
results, whether this command or an earlier one ran it (``--only`` adds studies to it).
Each study's rows and run note are kept beside the report (``data/``), so that a clone
without ``--output`` resumes a long study and writes the report again; a study with no
rows in either place keeps its section of the existing report.
Every planner run has a node budget, so a seed gives the same numbers on any machine. The
full size takes a day or more on two cores (Tables 2-3 at the paper's 20 starts x 50 runs
dominate); ``--quick`` runs a small version of every study in minutes and writes its
report under ``--output``, not over the full one in docs/results/paper/.
"""

from __future__ import annotations

import argparse
import datetime
import gzip
import json
import os
import pathlib
import platform
import shlex
import shutil
import subprocess
import sys
import time

from campaign_engine import add_cluster_arguments, run_campaign
from paper_studies import STUDIES

ROOT = pathlib.Path(__file__).resolve().parents[1]


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument(
        '--quick', action='store_true', help='a small version of every study (minutes)'
    )
    parser.add_argument(
        '--only',
        nargs='+',
        choices=list(STUDIES),
        default=list(STUDIES),
        metavar='STUDY',
        help=f'run these studies only (default all: {" ".join(STUDIES)})',
    )
    parser.add_argument(
        '--output', type=pathlib.Path, default=pathlib.Path('output/reproduce_paper')
    )
    parser.add_argument(
        '--report-dir',
        type=pathlib.Path,
        default=None,
        help='where README.md and the figures go (default docs/results/paper, or '
        'OUTPUT/quick-report with --quick)',
    )
    add_cluster_arguments(parser, cores_per_mission=1)
    args = parser.parse_args(argv)
    args.output = args.output / ('quick' if args.quick else 'full')
    if args.report_dir is None:
        args.report_dir = (
            args.output / 'quick-report' if args.quick else ROOT / 'docs' / 'results' / 'paper'
        )
    return args


def commit() -> str:
    def git(*words):
        return subprocess.run(
            ['git', '-C', str(ROOT), *words], capture_output=True, text=True
        ).stdout.strip()

    head = git('rev-parse', '--short', 'HEAD') or 'unknown'
    # Results files (this report's own, from an earlier run) do not change what produced them.
    changed = git('status', '--porcelain', '--untracked-files=no', '--', '.', ':!docs/results')
    return head + (' (with uncommitted changes)' if changed else '')


def machine() -> str:
    cpu = 'unknown CPU'
    try:
        cpu = next(
            line.split(':', 1)[1].strip()
            for line in open('/proc/cpuinfo')
            if line.startswith('model name')
        )
    except (OSError, StopIteration):
        pass
    try:
        memory = f', {os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30:.0f} GiB'
    except (ValueError, OSError):
        memory = ''
    python = platform.python_version()
    return f'{os.cpu_count()} cores, {cpu}{memory}, {platform.platform()}, Python {python}'


def output_files(args, name: str) -> tuple[pathlib.Path, pathlib.Path]:
    """Return where ``--output`` holds a study's rows (JSON) and its last run's note."""
    return args.output / f'{name}.json', args.output / f'{name}.run.json'


def kept(args, name: str) -> tuple[pathlib.Path, pathlib.Path]:
    """Return where the report keeps a study's rows (gzipped JSON) and its last run's note."""
    data = args.report_dir / 'data'
    return data / f'{name}.json.gz', data / f'{name}.run.json'


def restore(name: str, args) -> None:
    """Give ``--output`` the rows and note kept beside the report, where it has none."""
    results, note_file = output_files(args, name)
    kept_rows, kept_note = kept(args, name)
    if kept_rows.exists() and kept_note.exists() and not results.exists():
        results.write_bytes(gzip.decompress(kept_rows.read_bytes()))
        shutil.copyfile(kept_note, note_file)


def keep(name: str, args) -> None:
    """Keep a study's rows and note beside the report (Fig. 9's closed loop: ~1.5 MB)."""
    results, note_file = output_files(args, name)
    kept_rows, kept_note = kept(args, name)
    kept_rows.parent.mkdir(exist_ok=True)
    # mtime 0: the same rows give the same file, so git sees no change where there is none.
    kept_rows.write_bytes(gzip.compress(results.read_bytes(), compresslevel=9, mtime=0))
    shutil.copyfile(note_file, kept_note)


def earlier_sections(report: pathlib.Path) -> dict[str, list[str]]:
    """Return the sections of an existing report by title (its ``## `` headings)."""
    sections: dict[str, list[str]] = {}
    if report.exists():
        lines: list[str] = []
        for line in report.read_text().split('\n'):
            if line.startswith('## '):
                lines = sections.setdefault(line[3:], [])
            lines.append(line)
    return sections


def run_study(name: str, args, command: str) -> None:
    """Run one study's missing runs and note how, beside its results."""
    study = STUDIES[name]
    print(f'\n== {study.title} ({study.size(args.quick)})', flush=True)
    results, note_file = output_files(args, name)
    todo = study.runs(args.quick, args.output)
    wanted = {key for key, _, _ in todo}
    held = (
        {study.key_of(r) for r in json.loads(results.read_text())} & wanted
        if args.resume and results.exists()
        else set()
    )
    if held == wanted and note_file.exists():
        print("every run is in the results already; its last run's note stands", flush=True)
        return
    started = time.perf_counter()
    # The code that runs is the code at the start (run_benchmark.sh built it then): commits
    # made while a long study runs do not change what produced its results.
    built_from = commit()
    # A closed-loop mission needs the CPU of the machine it stands in for: fewer at once.
    workers = args.workers
    args.workers = max(1, workers // study.cores_per_run)
    try:
        run_campaign(todo, results, args, key_of=study.key_of, describe=study.describe)
    finally:
        args.workers = workers
    note = {
        'command': command,
        'commit': built_from,
        'date': datetime.date.today().isoformat(),
        'machine': machine(),
        'wall': round(time.perf_counter() - started),
        'resumed': bool(held),
    }
    note_file.write_text(json.dumps(note, indent=1) + '\n')
    keep(name, args)


def section(name: str, args) -> list[str]:
    """Return a study's section of the report, from its results and the note of its last run."""
    study = STUDIES[name]
    wanted = {key for key, _, _ in study.runs(args.quick, args.output)}
    results, note_file = output_files(args, name)
    rows = [r for r in json.loads(results.read_text()) if study.key_of(r) in wanted]
    note = json.loads(note_file.read_text())
    return [
        f'## {study.title}',
        '',
        f'- **Size:** {study.size(args.quick)}; {len(rows)} of {len(wanted)} runs in the results',
        f'- **Command:** `{note["command"]}`',
        f'- **Commit:** {note["commit"]}; **date:** {note["date"]}',
        f'- **Machine:** {note["machine"]}',
        f'- **Wall time:** {note["wall"]} s'
        + (" (its last run, which went on from earlier runs' results)" if note['resumed'] else ''),
        '',
        study.section(rows, args.report_dir),
        '',
    ]


def main(argv=None) -> int:
    args = parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    args.report_dir.mkdir(parents=True, exist_ok=True)
    command = 'scripts/run_benchmark.sh reproduce_paper ' + shlex.join(
        sys.argv[1:] if argv is None else argv
    )
    for name in STUDIES:
        restore(name, args)
    for name in args.only:
        run_study(name, args, command)
    # Every study with results, run by this command or an earlier one: one report.
    report = args.report_dir / 'README.md'
    earlier = earlier_sections(report)
    done = [name for name in STUDIES if output_files(args, name)[1].exists()]
    lines = [
        "# The paper's experiments, reproduced" + (' (quick version)' if args.quick else ''),
        '',
        'Song et al., "Herding by caging", Autonomous Robots: our numbers beside the paper\'s, '
        'one section per study with the command, commit and machine that produced it; '
        'benchmarks/paper_studies.py says what each study runs, and data/ holds the rows of '
        'each study run since they were kept there (gzipped JSON). '
        '`scripts/run_benchmark.sh reproduce_paper'
        + (' --quick' if args.quick else '')
        + ' --resume` runs what is missing and writes it again.',
        '',
    ]
    missing = [
        STUDIES[name].title
        for name in STUDIES
        if name not in done and STUDIES[name].title not in earlier
    ]
    if missing:
        lines += ['Not run yet: ' + '; '.join(missing) + '.', '']
    for name in STUDIES:
        if name in done:
            lines += section(name, args)
        elif STUDIES[name].title in earlier:  # its rows are on another machine: as it was
            lines += earlier[STUDIES[name].title]
    report.write_text('\n'.join(lines))
    print(f'\nreport: {report}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
