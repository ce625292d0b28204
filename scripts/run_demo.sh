#!/usr/bin/env bash
# The main job: the closed-loop herding demo over DDS.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$ROOT/scripts/bootstrap.sh"
echo "run_demo: the closed-loop demo (planner, sheep, simulated world and bridges over DDS) is" >&2
echo "run_demo: not there yet; it is the subject of the closed-loop issue. The workspace is built." >&2
exit 2
