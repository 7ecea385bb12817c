# Source this file (bash): takes a ROS_DOMAIN_ID no other run on this host holds, and holds it
# (an flock on /tmp/tanker_ros_domain_<id>.lock) until the sourcing shell exits. Domains 100-199.
_tanker_pick_domain() {
  local id fd
  for ((i = 0; i < 100; i++)); do
    id=$(( 100 + ( ($$ + i) % 100 ) ))
    exec {fd}>"/tmp/tanker_ros_domain_$id.lock"
    if flock -n "$fd"; then export ROS_DOMAIN_ID=$id; TANKER_DOMAIN_FD=$fd; return 0; fi
    exec {fd}>&-
  done
  echo "no free ROS_DOMAIN_ID in 100-199" >&2; return 1
}
[[ -n ${TANKER_DOMAIN_FD:-} ]] || _tanker_pick_domain
