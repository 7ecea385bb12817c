# Source this file (bash): puts the workspace's install/ and .venv on the paths, the way
# `source install/setup.bash` would on a full ROS 2 Jazzy install, and keeps ROS traffic on
# this host. It does not pick a ROS_DOMAIN_ID; scripts/ros_domain.sh does.
_tanker_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export TANKER_ROOT=$_tanker_root
export PATH="$_tanker_root/.venv/bin:$PATH"
export AMENT_PREFIX_PATH="$_tanker_root/install:$_tanker_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export PYTHONPATH="$_tanker_root/install/lib/python3.11/site-packages${PYTHONPATH:+:$PYTHONPATH}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
unset _tanker_root
