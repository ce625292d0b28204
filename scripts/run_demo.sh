#!/usr/bin/env bash
# The main job: the closed-loop herding demo over DDS (planner, sheep, simulated world and
# one mocap bridge per herder, each its own process). Sets the workspace up first.
#   scripts/run_demo.sh [--map NAME|FILE] [--herders N] [--sheep M] [--modes wander,escape]
#                       [--ratio T_R/T_H] [--seed S] [--output DIR] ...   (--help for all)
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$ROOT/scripts/bootstrap.sh"
# shellcheck disable=SC1091
. "$ROOT/scripts/env.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
exec "$ROOT/install/herding_bringup/lib/herding_bringup/herding_demo" "$@"
