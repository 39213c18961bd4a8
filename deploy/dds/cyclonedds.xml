<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS domain configuration used by Pendant when CYCLONEDDS_URI is not set (an explicit
     CYCLONEDDS_URI wins, e.g. to pick the network interface inside user-mode-linux:
     <General><Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces></General>). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <!-- Multicast for discovery only, user data unicast. Cyclone's default also sends a topic's
           samples by multicast once it has two or more readers, to the one default group that every
           participant on the host joins: each process then wakes for every such sample and drops
           what it does not read. With unicast a writer sends one datagram per matched reader and no
           one else pays (bench/results/recorder_realtime.json: a recorder beside the stack, i.e. a
           second reader of every topic). -->
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <!-- A participant announces itself every second (Cyclone's default: 30 s, capped by the
           lease): a Fast DDS participant that starts after the Cyclone ones, on a network without
           multicast, finds them at their next announcement, not seconds later. -->
      <SPDPInterval>1s</SPDPInterval>
    </Discovery>
    <Internal>
      <!-- Without a key hash Fast DDS readers ignore a Cyclone writer's graceful dispose/unregister
           for the whole lease (10 s); with it, about 180 ms (docs/dds-interop.md). -->
      <GenerateKeyhash>true</GenerateKeyhash>
    </Internal>
  </Domain>
</CycloneDDS>
