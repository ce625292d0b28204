#!/usr/bin/env bash
# The test command: set up (or check) the workspace, lint it with ruff, type-check the
# caging and planning API with mypy, then run every test, unit and system, with pytest. Extra arguments go to pytest (e.g. -k roundtrip, -x).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$ROOT/scripts/bootstrap.sh"
# shellcheck disable=SC1091
. "$ROOT/scripts/env.sh"
cd "$ROOT"
echo "run_tests: ruff check"
ruff check --quiet . || { echo "run_tests: ruff found problems (ruff.toml has the rules)" >&2; exit 1; }
echo "run_tests: mypy (mypy.ini)"
mypy || { echo "run_tests: mypy found problems" >&2; exit 1; }
echo "run_tests: python -m pytest $*"
exec python -m pytest "$@"
