<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The project's default Fast DDS participant (scripts/transport.sh sets it): UDPv4 on the
  loopback interface only, and no shared-memory transport.

  Why not ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST alone: rmw_fastrtps then configures the
  transports itself, shared memory included. A reader process stopped (SIGSTOP, a debugger,
  a hung node) while one of its threads holds a shared-memory port's interprocess mutex blocks
  every writer to that port until it runs again: the simulator stalled for the whole freeze
  (docs/FAILURES.md, "A frozen node can stall the simulator"). Over UDP a stopped reader's
  socket fills and further datagrams are dropped (the reliable protocol repeats them); no
  writer waits for it.

  The writer and reader timers are the radio profile's (config/fastdds_radio.xml): a reliable
  writer learns that a reader missed a sample only from the ACKNACK the reader sends in answer
  to a HEARTBEAT, every 3 s by default. A reader that fell behind on a loaded machine (its
  socket full, datagrams dropped) then waited up to 3 s for each repair, and the recorder closed
  its bag before some of them came (docs/FAILURES.md, "The demo's bag lost the run's last
  ticks"). Heartbeats go out only while samples are unacknowledged.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>usv_loopback_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="usv_loopback_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>usv_loopback_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
  <data_writer profile_name="usv_loopback_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      <nackResponseDelay><sec>0</sec><nanosec>0</nanosec></nackResponseDelay>
    </times>
  </data_writer>
  <data_reader profile_name="usv_loopback_reader" is_default_profile="true">
    <times>
      <heartbeatResponseDelay><sec>0</sec><nanosec>0</nanosec></heartbeatResponseDelay>
    </times>
  </data_reader>
</profiles>
