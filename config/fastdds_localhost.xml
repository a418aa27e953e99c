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
</profiles>
