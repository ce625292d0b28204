#!/usr/bin/env bash
# Run one benchmark script from benchmarks/ in the workspace environment.
#   scripts/run_benchmark.sh NAME [ARGS...]     e.g. scripts/run_benchmark.sh cage_verification
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
name=${1:?usage: scripts/run_benchmark.sh NAME [ARGS...]; names: $(ls "$ROOT/benchmarks" | sed -n 's/\.py$//p' | tr '\n' ' ')}
shift
[ -f "$ROOT/benchmarks/$name.py" ] || { echo "no benchmark $name in benchmarks/" >&2; exit 2; }
"$ROOT/scripts/bootstrap.sh" >&2
# shellcheck disable=SC1091
. "$ROOT/scripts/env.sh"
exec python "$ROOT/benchmarks/$name.py" "$@"
