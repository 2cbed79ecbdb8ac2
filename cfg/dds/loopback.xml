<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 on loopback only: interface lo, no multicast, the one peer 127.0.0.1.
     The juggler (and the emulator) always put the config's dds.interface in place of the
     interface placeholder below, and refuse an XML without it; Cyclone binds only that
     interface. Cyclone's own tools (ddsperf, via CYCLONEDDS_URI=file://...) expand it from the
     environment: set JUGGLER_DDS_INTERFACE=lo for them. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${JUGGLER_DDS_INTERFACE}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
