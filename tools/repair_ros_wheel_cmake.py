#!/usr/bin/env python3
"""
Rewrite the build-machine paths baked into the ROS 2 PyPI wheels' CMake exports.

The ``ros-jazzy-*`` wheels were built on a manylinux image whose interpreter lives
in ``/opt/python/cp311-cp311``. Their exported ``*__rosidl_generator_pyExport.cmake``
files name that interpreter's include directory and its numpy include directory in
``INTERFACE_INCLUDE_DIRECTORIES``; CMake refuses to generate any interface package
that depends on those targets because the directories do not exist here. This
script points them at this interpreter's include directory and numpy's
``get_include()``. It is idempotent: a second run finds nothing to change.

Usage: repair_ros_wheel_cmake.py PREFIX   (the virtual environment, which is the ROS prefix)
"""

import pathlib
import re
import sys
import sysconfig

import numpy

# The manylinux interpreter prefix, e.g. /opt/python/cp311-cp311.
_BUILD_PREFIX = r'/opt/python/cp3\d+-cp3\d+'
_PYTHON_INCLUDE = re.compile(_BUILD_PREFIX + r'/include/python3\.\d+')
_NUMPY_INCLUDE = re.compile(
    _BUILD_PREFIX + r'/lib/python3\.\d+/site-packages/numpy/(?:_core|core)/include'
)


def repair(prefix: pathlib.Path) -> list[pathlib.Path]:
    python_include = sysconfig.get_paths()['include']
    numpy_include = numpy.get_include()
    for needed in (python_include, numpy_include):
        if not pathlib.Path(needed, 'Python.h' if needed == python_include else 'numpy').exists():
            raise SystemExit(
                f'error: {needed} has no headers; install the Python development files'
            )
    changed = []
    for cmake_file in sorted((prefix / 'share').glob('*/cmake/*.cmake')):
        text = cmake_file.read_text()
        if '/opt/python/' not in text:
            continue
        new = _NUMPY_INCLUDE.sub(numpy_include, text)
        new = _PYTHON_INCLUDE.sub(python_include, new)
        if new != text:
            cmake_file.write_text(new)
            changed.append(cmake_file)
    return changed


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    prefix = pathlib.Path(argv[1])
    if not (prefix / 'share').is_dir():
        print(
            f'error: {prefix} has no share/ directory; is it the ROS wheel prefix?',
            file=sys.stderr,
        )
        return 1
    changed = repair(prefix)
    left = [
        f
        for f in (prefix / 'share').glob('*/cmake/*.cmake')
        if _PYTHON_INCLUDE.search(f.read_text()) or _NUMPY_INCLUDE.search(f.read_text())
    ]
    if left:
        print(f'error: build-machine include paths remain in {left[0]}', file=sys.stderr)
        return 1
    print(
        f'repaired {len(changed)} CMake export file(s)'
        if changed
        else 'CMake exports already point at this interpreter'
    )
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
