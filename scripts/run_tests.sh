#!/usr/bin/env bash
# The test command: set up (or check) the workspace, then run every test, unit and
# system, with pytest. Extra arguments go to pytest (e.g. -k roundtrip, -x).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$ROOT/scripts/bootstrap.sh"
# shellcheck disable=SC1091
. "$ROOT/scripts/env.sh"
cd "$ROOT"
echo "run_tests: python -m pytest $*"
exec python -m pytest "$@"
