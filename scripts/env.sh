# Source me: `source scripts/env.sh` gives a shell with ROS 2 Jazzy, the built workspace and
# every entry point of every package on PATH (usv-plan, usv-batch, usv-analyze, sim_node,
# guidance_node, planner_node, recorder_node). Run scripts/setup.sh first (the other scripts
# do it for you).
#
# Unless you set ROS_AUTOMATIC_DISCOVERY_RANGE or FASTRTPS_DEFAULT_PROFILES_FILE, DDS runs over
# UDP on the loopback only, so nothing leaks onto a network, and without shared memory
# (scripts/transport.sh says why). It leaves ROS_DOMAIN_ID alone (scripts and tests pick their
# own).
_usv_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ -f /opt/ros/jazzy/setup.bash ] && [ -z "${USV_IGNORE_SYSTEM_ROS:-}" ]; then
  source /opt/ros/jazzy/setup.bash
fi
if [ -f "$_usv_root/.venv/bin/activate" ]; then
  source "$_usv_root/.venv/bin/activate"
  case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}";;
  esac
fi
if [ -f "$_usv_root/install/setup.bash" ]; then
  COLCON_CURRENT_PREFIX="$_usv_root/install" source "$_usv_root/install/setup.bash"
  for _usv_bin in "$_usv_root"/install/*/lib/*/; do
    case ":$PATH:" in *":${_usv_bin%/}:"*) ;; *) PATH="${_usv_bin%/}:$PATH";; esac
  done
  export PATH
else
  echo "scripts/env.sh: no install/ yet; run scripts/setup.sh" >&2
fi
export RMW_IMPLEMENTATION=${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
source "$_usv_root/scripts/transport.sh"
export USV_ROOT="$_usv_root"
unset _usv_root _usv_bin
