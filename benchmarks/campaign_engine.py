"""
Many missions at once on Dask distributed.

The engine under the campaigns (no_escape_campaign.py, offline_campaign.py).

A campaign is a list of missions, each a function call that returns one row (a dict of
plain values); the engine runs them on a Dask cluster -- a local one by default, with
``workers`` processes of one thread each, or the cluster whose scheduler is at
``--scheduler ADDRESS`` (``dask scheduler`` on one machine, ``dask worker ADDRESS`` on each
of the others, every one with this workspace at the same path and its environment:
``. scripts/env.sh`` and ``PYTHONPATH`` including ``benchmarks/``). Rows are gathered as
missions finish and written to the results file every few seconds and when the campaign
ends or stops; a campaign started again with ``--resume`` keeps the rows it holds and runs
only the other missions. Ctrl-C or SIGTERM stops it (the running missions are cancelled;
what finished is kept; a shell's background jobs ignore SIGINT, so stop those with kill).

How many missions at once: a closed-loop ROS mission needs the CPU of the machine it
stands in for (the planner alone takes most of a core), so one per two cores; an offline
mission is one process, one per core. Each ROS mission takes its ROS_DOMAIN_ID from the
lock files the demo and the test harness share (node_processes.free_domain_id).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Hashable
import json
import os
import pathlib
import signal
import sys
import time

WRITE_INTERVAL = 10.0  # [s] between rewrites of a campaign's results file


def add_cluster_arguments(parser: argparse.ArgumentParser, cores_per_mission: int) -> None:
    default = local_workers(cores_per_mission)
    parser.add_argument(
        '--scheduler',
        default='',
        metavar='ADDRESS',
        help='the Dask scheduler of a cluster to run on (e.g. tcp://10.0.0.2:8786); '
        'default: a local cluster',
    )
    parser.add_argument(
        '--workers',
        type=int,
        default=default,
        help=f'missions at once on the local cluster (default {default}: one per '
        f'{cores_per_mission} core{"s" if cores_per_mission > 1 else ""})',
    )
    parser.add_argument(
        '--resume',
        action='store_true',
        help='keep the missions already in the results file and run only the others',
    )


def local_workers(cores_per_mission: int) -> int:
    return max(1, (os.cpu_count() or 1) // cores_per_mission)


def _client(args):
    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        return Client(args.scheduler), None
    # Worker processes import the campaign modules from benchmarks/, as this process does.
    here = str(pathlib.Path(__file__).resolve().parent)
    os.environ['PYTHONPATH'] = os.pathsep.join(
        [here, *filter(None, [os.environ.get('PYTHONPATH')])]
    )
    cluster = LocalCluster(
        n_workers=max(1, args.workers),
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        memory_limit=0,
        silence_logs=40,
    )
    return Client(cluster), cluster


def _load_kernels_in_workers(client) -> None:
    """Load the planner's compiled kernels in every worker, joining now or later, up front."""
    from distributed.diagnostics.plugin import WorkerPlugin

    class PlannerKernels(WorkerPlugin):
        # So that no mission's planning time holds the second or so of loading them.
        name = 'herding-planner-kernels'

        def setup(self, worker):
            from herding_planner.jit import warm_up_kernels

            warm_up_kernels()

    client.register_plugin(PlannerKernels())


def run_campaign(
    missions: list[tuple[Hashable, Callable, tuple]],
    results: pathlib.Path,
    args,
    key_of: Callable[[dict], Hashable | None],
    describe: Callable[[dict], str],
) -> list[dict]:
    """
    Run every mission not already in ``results`` and return all rows.

    Missions are ``(key, function, arguments)``; with ``--resume`` the rows in ``results`` are
    kept. ``key_of(row)``: a finished row's key (None: run it again); ``describe(row)``: its
    progress line.
    """
    rows = json.loads(results.read_text()) if args.resume and results.exists() else []
    rows = [r for r in rows if key_of(r) is not None]
    done = {key_of(r) for r in rows}
    todo = [m for m in missions if m[0] not in done]
    print(
        f'{len(missions)} missions ({len(missions) - len(todo)} already done); '
        f'{"cluster " + args.scheduler if args.scheduler else f"{args.workers} local workers"}',
        flush=True,
    )
    if not todo:
        return rows
    from dask.distributed import as_completed

    client, cluster = _client(args)
    _load_kernels_in_workers(client)
    started = time.monotonic()
    futures = [
        client.submit(function, *arguments, key=f'mission-{k}', pure=False)
        for k, (key, function, arguments) in enumerate(todo)
    ]
    finished, written = 0, time.monotonic()
    # SIGTERM (a scheduler's or systemd's stop, or kill: background jobs of a shell ignore
    # SIGINT) stops the campaign as Ctrl-C does, with the rows written.
    terminate = signal.signal(signal.SIGTERM, _interrupt)
    keys = {f'mission-{k}': key for k, (key, _, _) in enumerate(todo)}
    failed = 0
    try:
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as exc:  # one mission's crash is not the campaign's end
                failed += 1
                print(f'mission {keys[future.key]} failed, no row: {exc!r}', flush=True)
                continue
            rows.append(row)
            finished += 1
            # Rewriting the whole file after every row grows with the square of the rows
            # (studies keep P_max traces): at most every few seconds, and at the end.
            if time.monotonic() - written >= WRITE_INTERVAL:
                _write(results, rows)
                written = time.monotonic()
            print(
                f'[{finished}/{len(todo)}, {time.monotonic() - started:.0f} s] {describe(row)}',
                flush=True,
            )
    except KeyboardInterrupt:
        print(
            f'stopped after {finished} of {len(todo)} missions; --resume goes on from here',
            flush=True,
        )
        client.cancel(futures)
    finally:
        if failed:
            print(f'{failed} missions failed; --resume runs them again', flush=True)
        signal.signal(signal.SIGTERM, terminate)
        _write(results, rows)
        client.close()
        if cluster is not None:
            cluster.close()
    return rows


def _interrupt(signum, frame):
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _write(results: pathlib.Path, rows: list[dict]) -> None:
    """Write the rows whole through a temporary file: a stop mid-write keeps the last file."""
    part = results.with_name(results.name + '.part')
    part.write_text(json.dumps(rows, indent=1) + '\n')
    part.replace(results)


def guarded_row(row: dict, run: Callable[..., dict], **arguments) -> dict:
    """
    ``row`` with the result of ``run(**arguments)``, or with ``error`` if it raised.

    A crash is a result of the campaign, not its end.
    """
    try:
        result = run(**arguments)
    except Exception as exc:
        return dict(row, error=f'{type(exc).__name__}: {exc}')
    return dict(row, error='', **result)


def outcome_text(row: dict) -> str:
    """Return an offline mission row's outcome for a progress line (its error, if it crashed)."""
    if row['error']:
        return row['error']
    return (
        f'{"done" if row["success"] else "NOT DONE"}, {row["steps"]} steps, {row["replans"]} '
        f're-plans, {row["simulated"]:.0f} s simulated, uncaged instants {row["uncaged"]}'
        + ('' if row['success'] else f' ({row["reason"]})')
    )


if __name__ == '__main__':
    sys.exit('campaign_engine is a module: run no_escape_campaign or offline_campaign')
