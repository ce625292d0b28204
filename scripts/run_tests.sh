#!/usr/bin/env bash
# The test command: set up (or check) the workspace, lint it with the Jazzy ament linters
# (ament_flake8, ament_pep257) and ruff, type-check the caging and planning API with mypy,
# then run every test, unit and system, with pytest. Extra arguments go to pytest (e.g.
# -k roundtrip, -x).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$ROOT/scripts/bootstrap.sh"
# shellcheck disable=SC1091
. "$ROOT/scripts/env.sh"
cd "$ROOT"
# The ament linters list every file they check; their logs keep that, the problems are shown.
mkdir -p log/lint
lint_paths=(src tests benchmarks tools)
echo "run_tests: ament_flake8 (log/lint/flake8.log)"
ament_flake8 "${lint_paths[@]}" >log/lint/flake8.log 2>&1 || {
    grep -E '^[^ ]+:[0-9]+:[0-9]+: ' log/lint/flake8.log >&2
    echo "run_tests: ament_flake8 found problems (log/lint/flake8.log)" >&2; exit 1; }
echo "run_tests: ament_pep257 (log/lint/pep257.log)"
ament_pep257 "${lint_paths[@]}" >log/lint/pep257.log 2>&1 || {
    grep -E ': D[0-9]{3}: |invalid syntax' log/lint/pep257.log >&2
    echo "run_tests: ament_pep257 found problems (log/lint/pep257.log)" >&2; exit 1; }
echo "run_tests: ruff check"
ruff check --quiet . || { echo "run_tests: ruff found problems (ruff.toml has the rules)" >&2; exit 1; }
echo "run_tests: mypy (mypy.ini)"
mypy || { echo "run_tests: mypy found problems" >&2; exit 1; }
echo "run_tests: python -m pytest $*"
exec python -m pytest "$@"
