<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 on a real network (cfg/lab.yaml): one named interface, Cyclone's default
     multicast discovery. The juggler always puts the config's dds.interface in place of the
     interface placeholder below (the same one as in loopback.xml), and refuses an XML without
     it; Cyclone binds only that interface, and the juggler checks that it did. Add <Peers> and
     set AllowMulticast false where the network has no multicast. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${JUGGLER_DDS_INTERFACE}"/>
      </Interfaces>
    </General>
  </Domain>
</CycloneDDS>
