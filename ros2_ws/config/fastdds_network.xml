<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile of the workspace on several machines (HH_NETWORK=subnet
  source ros2_ws/env.sh exports FASTRTPS_DEFAULT_PROFILES_FILE to this file,
  with ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET). The default is
  fastdds_loopback.xml: nothing leaves the machine.

  1. Shared memory with 64 MiB segments instead of the default 512 KiB, as in
     fastdds_loopback.xml: best-effort samples larger than the segment (a
     640x480 PointCloud2 is 4.9 MB) are otherwise dropped between processes
     of one machine (ros2/rmw_fastrtps#739).
  2. UDPv4 on every interface (no interfaceWhiteList): discovery multicasts
     to 239.255.0.1 out of each of them, and data goes by unicast to the
     other machines. ROS_STATIC_PEERS (addresses separated by ';') adds
     unicast discovery of machines that multicast does not reach.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>hh_shm</transport_id>
      <type>SHM</type>
      <segment_size>67108864</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>hh_udp_any</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="hh_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>hh_shm</transport_id>
        <transport_id>hh_udp_any</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
