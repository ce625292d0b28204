# Source this (after scripts/bootstrap.sh) to get the workspace's ROS 2 environment:
# the virtual environment, the venv as the ROS prefix, the colcon overlay in install/,
# and DDS confined to this machine.
#   . scripts/env.sh
_herding_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
_herding_venv=${HERDING_VENV:-$_herding_root/.venv}
if [ ! -f "$_herding_root/install/setup.bash" ]; then
    echo "scripts/env.sh: run scripts/bootstrap.sh first" >&2
    return 1 2>/dev/null || exit 1
fi
# shellcheck disable=SC1091
. "$_herding_venv/bin/activate"
export AMENT_PREFIX_PATH=$_herding_venv CMAKE_PREFIX_PATH=$_herding_venv
# colcon's setup scripts read unset variables; they are not written for `set -u`.
_herding_nounset=$(set -o | awk '$1 == "nounset" {print $2}')
set +u
# shellcheck disable=SC1091
. "$_herding_root/install/setup.bash"
[ "$_herding_nounset" = on ] && set -u
# Never let DDS leave this machine unless the user says otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
unset _herding_root _herding_venv _herding_nounset
