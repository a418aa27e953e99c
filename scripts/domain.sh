# Source me from a script: picks a ROS_DOMAIN_ID of this process's own (unless the user set
# one) and holds a lock on it for the script's lifetime, so scripts and tests that run at once
# never share a domain. Also sets the loopback-only transport unless the user chose otherwise
# (scripts/transport.sh).
if [ -z "${ROS_DOMAIN_ID:-}" ]; then
  _usv_start=$(( (RANDOM % 100) + 1 ))
  for _usv_k in $(seq 0 99); do
    _usv_id=$(( ((_usv_start + _usv_k) % 100) + 1 ))
    exec {USV_DOMAIN_LOCK_FD}>"/tmp/usv-ros-domain-$_usv_id.lock"
    if flock -n "$USV_DOMAIN_LOCK_FD"; then
      export ROS_DOMAIN_ID=$_usv_id
      break
    fi
    exec {USV_DOMAIN_LOCK_FD}>&-
  done
  unset _usv_start _usv_k _usv_id
  [ -n "${ROS_DOMAIN_ID:-}" ] || { echo "no free ROS domain id in 1..100" >&2; exit 2; }
fi
source "$(dirname "${BASH_SOURCE[0]}")/transport.sh"
