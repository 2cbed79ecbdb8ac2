<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 on loopback only: interface lo, no multicast, the one peer 127.0.0.1.
     The juggler puts the YAML's dds.interface in place of the interface placeholder below; other
     tools (ddsperf, via CYCLONEDDS_URI=file://...) get Cyclone's own shell-style expansion: the
     environment variable JUGGLER_DDS_INTERFACE, or lo when it is unset. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${JUGGLER_DDS_INTERFACE:-lo}"/>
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
