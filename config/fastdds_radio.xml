<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile for vessel-to-shore radio links that lose packets (see README, "Links").

  Use it on every host of the team (Jazzy ships Fast DDS 2.14, which reads the first name; Fast
  DDS 3 reads the second):
    export FASTRTPS_DEFAULT_PROFILES_FILE=$PWD/config/fastdds_radio.xml
    export FASTDDS_DEFAULT_PROFILES_FILE=$PWD/config/fastdds_radio.xml

  Why: a reliable writer learns that a reader missed a sample only from the reader's ACKNACK,
  which the reader sends in answer to the writer's HEARTBEAT. Fast DDS sends a periodic HEARTBEAT
  every 3 s by default, and the lockstep loop has one sample in flight per topic: a lost sample
  then stalls the whole team for up to 3 s (the simulator failsafes a vessel after its
  command_timeout_s, 1 s). With a 50 ms heartbeat and immediate answers, a loss costs about
  50 ms plus one round trip. Heartbeats are sent only while samples are unacknowledged, so an
  idle or loss-free link carries almost none of them. ROS QoS (reliability, durability,
  history, depth) still comes from the nodes (usv_msgs_py.ros.qos): only the protocol's timers
  are set here.
-->
<profiles xmlns="http://www.eprosima.com">
  <data_writer profile_name="usv_radio_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
    </times>
  </data_writer>
  <data_reader profile_name="usv_radio_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
