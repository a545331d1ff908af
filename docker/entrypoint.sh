#!/usr/bin/env bash
# Source ROS 2 and the boomstab workspace, then run the command (default: the bringup).
set -eo pipefail
# shellcheck source=/dev/null
source "/opt/ros/${ROS_DISTRO:-jazzy}/setup.bash"
# shellcheck source=/dev/null
source /ws/install/setup.bash
exec "$@"
