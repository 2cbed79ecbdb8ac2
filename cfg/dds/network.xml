<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 on a real network (cfg/lab.yaml): one named interface, Cyclone's default
     multicast discovery. The juggler replaces ${JUGGLER_DDS_INTERFACE:-eth0} with the YAML's
     dds.interface. Add <Peers> and set AllowMulticast false where the network has no multicast. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${JUGGLER_DDS_INTERFACE:-eth0}"/>
      </Interfaces>
    </General>
  </Domain>
</CycloneDDS>
