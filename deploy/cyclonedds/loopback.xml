<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS configuration for runs on one machine: loopback only, unicast discovery.
     The launcher and the tests point CYCLONEDDS_URI here unless the user has set it.
     Loopback has no multicast, so participants find each other through the peer list with
     automatically assigned participant indices (each index is one UDP port pair). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
