<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the workspace (ros2_ws/env.sh exports
  FASTRTPS_DEFAULT_PROFILES_FILE to this file).

  1. Shared memory with 64 MiB segments instead of the default 512 KiB:
     best-effort samples larger than the segment (a 640x480 PointCloud2 is
     4.9 MB) are otherwise dropped between processes (ros2/rmw_fastrtps#739).
  2. UDP restricted to the loopback interface: together with
     ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST nothing leaves this machine.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>hh_shm</transport_id>
      <type>SHM</type>
      <segment_size>67108864</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>hh_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="hh_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>hh_shm</transport_id>
        <transport_id>hh_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
