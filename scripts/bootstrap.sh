#!/usr/bin/env bash
# Set up the workspace on a fresh Debian 12 / Python 3.11 machine, or check that an
# earlier set-up is still current:
#   1. a project-local virtual environment (.venv, or $HERDING_VENV),
#   2. the pinned ROS 2 Jazzy wheels and Python dependencies (requirements.txt),
#   3. the wheels' CMake exports repaired to this interpreter's include paths,
#   4. `colcon build` of the packages under src/,
#   5. the planner's numba kernels compiled into the per-user cache (herding_planner/jit.py;
#      a minute or two once per machine and kernel version, seconds after that).
# Each step is skipped when what it depends on has not changed, so a second run
# finishes in seconds. Step output goes to log/bootstrap/<step>.log; on failure the
# script names the step, the first error lines and the log, and exits non-zero.
#
# Usage: scripts/bootstrap.sh [--force]     (--force redoes every step)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
VENV=${HERDING_VENV:-$ROOT/.venv}
LOGDIR=$ROOT/log/bootstrap
FORCE=0
[ "${1:-}" = "--force" ] && FORCE=1

say() { printf 'bootstrap: %s\n' "$*"; }
die() { printf 'bootstrap: error: %s\n' "$*" >&2; exit 1; }

# run_step NAME COMMAND...: run a step with its output in log/bootstrap/NAME.log.
run_step() {
    local name=$1; shift
    local log=$LOGDIR/$name.log
    mkdir -p "$LOGDIR"
    if ! "$@" >"$log" 2>&1; then
        printf 'bootstrap: error: step "%s" failed. First error lines:\n' "$name" >&2
        { grep -E '(^|[^A-Za-z])(error|Error|ERROR|Failed|failed)([^A-Za-z]|$)' "$log" \
            || tail -n 8 "$log"; } | awk '!seen[$0]++' | head -n 8 | sed 's/^/    /' >&2
        printf 'bootstrap: full output: %s\n' "$log" >&2
        exit 1
    fi
}

# --- 0. prerequisites ---------------------------------------------------------
PYTHON=${HERDING_PYTHON:-}
if [ -z "$PYTHON" ]; then
    for candidate in python3.11 python3; do
        if command -v "$candidate" >/dev/null 2>&1 &&
           "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
            PYTHON=$(command -v "$candidate"); break
        fi
    done
fi
[ -n "$PYTHON" ] || die "Python 3.11 not found (the ROS 2 Jazzy wheels are built for CPython 3.11); set HERDING_PYTHON"

missing=()
for tool in cmake make gcc g++; do command -v "$tool" >/dev/null 2>&1 || missing+=("$tool"); done
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        say "installing build tools (${missing[*]}) with apt-get"
        run_step apt-update apt-get update
        run_step apt-install env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends cmake make gcc g++
    else
        die "missing build tools: ${missing[*]}; install them (Debian: apt-get install cmake make gcc g++)"
    fi
fi

# --- 1. virtual environment ----------------------------------------------------
if [ $FORCE = 1 ] || ! "$VENV/bin/python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
    say "creating the virtual environment in $VENV"
    rm -rf "$VENV"
    run_step venv "$PYTHON" -m venv "$VENV"
else
    say "reusing the virtual environment in $VENV"
fi

# --- 2. pinned dependencies ------------------------------------------------------
req_hash=$(sha256sum "$ROOT/requirements.txt" | cut -d' ' -f1)
req_stamp=$VENV/.herding-requirements.sha256
if [ $FORCE = 1 ] || [ "$(cat "$req_stamp" 2>/dev/null)" != "$req_hash" ]; then
    say "installing the pinned ROS 2 Jazzy wheels and Python dependencies (a few minutes on a new machine)"
    # Disable the wheels' re-exec bootstrapper while pip runs: it is not needed here.
    run_step pip-install env _ROS_WHEELS_BOOTSTRAP_COMPLETE=1 \
        "$VENV/bin/python" -m pip install --disable-pip-version-check -r "$ROOT/requirements.txt"
    echo "$req_hash" >"$req_stamp"
    rm -f "$ROOT/install/.herding-build.sha256"
else
    say "dependencies match requirements.txt"
fi

# --- 3. CMake export repair -------------------------------------------------------
run_step repair-cmake env _ROS_WHEELS_BOOTSTRAP_COMPLETE=1 \
    "$VENV/bin/python" "$ROOT/tools/repair_ros_wheel_cmake.py" "$VENV"
say "$(tail -n 1 "$LOGDIR/repair-cmake.log")"

# --- 4. colcon build ------------------------------------------------------------------
# The build is current when neither the sources nor the environment changed.
build_hash=$(cd "$ROOT" && {
    echo "$req_hash $VENV"
    find src colcon.meta -type f ! -path '*/__pycache__/*' ! -name '*.pyc' -print0 |
        sort -z | xargs -0 sha256sum
} | sha256sum | cut -d' ' -f1)
build_stamp=$ROOT/install/.herding-build.sha256
if [ $FORCE = 1 ] || [ ! -f "$ROOT/install/setup.bash" ] || [ "$(cat "$build_stamp" 2>/dev/null)" != "$build_hash" ]; then
    say "building the workspace with colcon"
    (
        cd "$ROOT"
        # shellcheck disable=SC1091
        . "$VENV/bin/activate"
        export AMENT_PREFIX_PATH=$VENV CMAKE_PREFIX_PATH=$VENV
        run_step colcon-build colcon build --event-handlers console_cohesion+ summary+
    )
    echo "$build_hash" >"$build_stamp"
else
    say "the colcon build in install/ is up to date"
fi

# --- 5. the planner's compiled kernels ---------------------------------------------------
(
    cd "$ROOT"
    # shellcheck disable=SC1091
    . "$VENV/bin/activate"
    set +u
    # shellcheck disable=SC1091
    . "$ROOT/install/setup.bash"
    set -u
    if ! python -c "import sys; from herding_planner.jit import kernels_compiled; sys.exit(not kernels_compiled())"; then
        say "compiling the planner's kernels with numba (once per machine; a minute or two)"
    fi
    run_step kernels python -m herding_planner.jit
)
say "$(tail -n 1 "$LOGDIR/kernels.log")"
say "ready"
