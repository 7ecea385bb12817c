#!/usr/bin/env bash
# The main job: set-up (idempotent), then the paper's Fig. 4 scenario (45 deg course change at
# 24 m depth) through the three ROS 2 nodes, recorded to a rosbag2 MCAP bag, with figures and
# metrics.json. Usage: scripts/run_paper.sh [SCENARIO] [run_scenario.sh options]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh" --quiet
scenario=${1:-fig4_45deg_24m}
shift || true
exec "$root/scripts/run_scenario.sh" "$scenario" "$@"
