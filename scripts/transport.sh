# Sourced by env.sh and domain.sh: the DDS transport of the project's graphs, unless you chose.
#
# Default: every participant uses UDPv4 on the loopback only and no shared memory
# (config/fastdds_localhost.xml, whose comment says why: a stopped node must not be able to
# block the simulator's publishes), with ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT so that
# rmw_fastrtps leaves the profile's transports alone (LOCALHOST would add shared memory back).
# Nothing leaves the machine: the one interface allowed is 127.0.0.1. If you set
# ROS_AUTOMATIC_DISCOVERY_RANGE or FASTRTPS_DEFAULT_PROFILES_FILE yourself, nothing is changed.
if [ -z "${ROS_AUTOMATIC_DISCOVERY_RANGE:-}" ] && [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT
  # Fast DDS 2.14 (Jazzy's) reads the first name, Fast DDS 3 the second.
  FASTRTPS_DEFAULT_PROFILES_FILE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/config/fastdds_localhost.xml"
  export FASTRTPS_DEFAULT_PROFILES_FILE FASTDDS_DEFAULT_PROFILES_FILE=$FASTRTPS_DEFAULT_PROFILES_FILE
fi
