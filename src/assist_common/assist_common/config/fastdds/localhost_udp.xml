<?xml version="1.0" encoding="UTF-8" ?>
<!--
  What ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST gives a Fast DDS participant (rmw_fastrtps:
  discovery by unicast to 127.0.0.1, no multicast, up to 32 participants per host), with UDP
  on the loopback interface as the only transport: no shared-memory transport, whose port
  health check can hold a DataWriter's write (so a 500 Hz loop's publish) for a third of a
  second when a reader joins. assist_common.middleware points processes at this file.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>assist_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="assist_localhost_udp" is_default_profile="true">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <userTransports>
          <transport_id>assist_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
