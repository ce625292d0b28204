"""
numba's ``njit`` with the project's settings, and the warm-up that compiles them all.

This module also decides where compiled kernels are cached.

Kernels are compiled on first use and cached on disk, once per machine, in
``$NUMBA_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/herding_planner`` (by default
``~/.cache/herding_planner``): a place a non-root user can write, even when the
workspace is installed read-only. Each set of kernel sources gets a folder of its own
(named by a hash of them and the numba version), because numba checks only a
kernel's own file for changes, not the files of the kernels it calls: an edited
kernel therefore never runs beside stale callers. ``python -m herding_planner.jit``
compiles everything now (scripts/bootstrap.sh runs it after each build).

Written for numba >= 0.58 (Ubuntu 24.04's python3-numba): plain arrays and scalars
only, no typed containers, no fast-math (results must equal the reference code's
floating-point operations).
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import pathlib
import sys
import time

import numba

# Every module with kernels; warm_up_kernels runs each one's ``warm_up`` (the samplers
# are compiled with the search that calls them).
KERNEL_MODULES = (
    'herding_planner.caging.compiled_delaunay',
    'herding_planner.caging.compiled_cage',
    'herding_planner.caging.compiled_persistence',
    'herding_planner.planning.compiled_motion',
    'herding_planner.caging.compiled_arrivals',
    'herding_planner.planning.sheep_prediction',
    'herding_planner.planning.compiled_guidance',
    'herding_planner.planning.compiled_tree',
    'herding_planner.planning.compiled_extension',
    'herding_planner.planning.compiled_shortcut',
    'herding_planner.planning.rrt_samplers',
    'herding_planner.planning.compiled_search',
)


def cache_directory() -> pathlib.Path:
    """Where this set of kernel sources keeps its machine code."""
    base = os.environ.get('NUMBA_CACHE_DIR') or os.path.join(
        os.environ.get('XDG_CACHE_HOME') or os.path.expanduser('~/.cache'), 'herding_planner'
    )
    digest = hashlib.sha256(numba.__version__.encode())
    for name in (__name__, *KERNEL_MODULES):
        spec = importlib.util.find_spec(name)
        if spec is not None and spec.origin:
            digest.update(pathlib.Path(spec.origin).read_bytes())
    return pathlib.Path(base) / f'kernels-{digest.hexdigest()[:16]}'


# Before any kernel is decorated: numba reads the setting when a cached kernel is made.
# (The setting is numba's, for the whole process; the planner's processes run no other
# numba code.)
numba.config.CACHE_DIR = str(cache_directory())


def njit(function=None, **options):
    """``numba.njit``, cached on disk and releasing the GIL."""
    options.setdefault('cache', True)
    options.setdefault('nogil', True)
    if function is None:
        return lambda f: numba.njit(f, **options)
    return numba.njit(function, **options)


def warm_up_kernels() -> float:
    """
    Compile, or load from the cache, every kernel now; returns the seconds it took.

    The planner node calls this before its planning processes start, so that no
    planning attempt pays for compilation.
    """
    started = time.perf_counter()
    for name in KERNEL_MODULES:
        warm_up = getattr(importlib.import_module(name), 'warm_up', None)
        if warm_up is not None:
            warm_up()
    try:
        _COMPLETE.touch()
    except OSError:
        pass  # a cache numba could not write either: it compiles in memory
    return time.perf_counter() - started


_COMPLETE = pathlib.Path(numba.config.CACHE_DIR) / 'complete'


def kernels_compiled() -> bool:
    """Whether every kernel of this set has been compiled into the cache already."""
    return _COMPLETE.exists()


def main() -> int:
    if kernels_compiled():
        print(
            f'planner kernels: loaded from {numba.config.CACHE_DIR} in {warm_up_kernels():.1f} s'
        )
    else:
        print(
            f'planner kernels: compiling (once per machine) into {numba.config.CACHE_DIR} ...',
            flush=True,
        )
        print(f'planner kernels: compiled in {warm_up_kernels():.0f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
