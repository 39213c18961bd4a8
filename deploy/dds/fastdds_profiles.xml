<?xml version="1.0" encoding="UTF-8"?>
<!-- Pendant QoS profiles for Fast DDS. Fast DDS's native XML profile format, loaded with
     DomainParticipantFactory::load_XML_profiles_file.
     Keep the profiles equal to the other vendor's file (tests/dds checks it): Pendant code names
     profiles, never QoS values. Durations: sec + nanosec. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!-- Flight-controller samples (500 Hz attitude, 100 Hz velocity): best effort, no retransmission of
       an old sample. The reader keeps the last 10: as long as imu_ingest's staleness bounds (20 ms of
       500 Hz attitude, 100 ms of 100 Hz velocity), so a reader woken late still gets every sample it
       would accept (the EKF uses each one; imu_ingest merges them by sample time). Depth 4 lost
       ~12 samples in 2 min to the 2-core VM's stalls (bench/soak).
       Deadline 20 ms: two missed 100 Hz samples make a sensor stale. -->
  <data_writer profile_name="sensor">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>20000000</nanosec></period></deadline>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="sensor">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>20000000</nanosec></period></deadline>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>

  <!-- Derived 500 Hz chain (measurement, estimate, thrusts): reliable, history of 12 = the 20 ms
       staleness bound at the chain's 600 samples/s (500 Hz attitude + 100 Hz velocity). -->
  <data_writer profile_name="stream">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>12</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>20000000</nanosec></period></deadline>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="stream">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>12</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>20000000</nanosec></period></deadline>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>

  <!-- Wrench commands: exclusive ownership between competing controllers. MANUAL_BY_TOPIC liveliness with a
       50 ms lease asserted by writing is the only setting that fails over fast on both vendors
       (docs/dds-interop.md: 50-53 ms); writers must write faster than every 50 ms. The deadline equals
       the lease: a Fast DDS reader also hands ownership over on a missed deadline, and a shorter
       one (10 ms tried) made ownership flap whenever the 2-core machine stalled the writer. -->
  <data_writer profile_name="command">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
      <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><sec>0</sec><nanosec>50000000</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>10000000</nanosec></announcement_period></liveliness>
      <ownership><kind>EXCLUSIVE</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="command">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <deadline><period><sec>0</sec><nanosec>50000000</nanosec></period></deadline>
      <liveliness><kind>MANUAL_BY_TOPIC</kind><lease_duration><sec>0</sec><nanosec>50000000</nanosec></lease_duration><announcement_period><sec>0</sec><nanosec>10000000</nanosec></announcement_period></liveliness>
      <ownership><kind>EXCLUSIVE</kind></ownership>
    </qos>
  </data_reader>

  <!-- Latched state (active controller): late joiners get the current value. -->
  <data_writer profile_name="state">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="state">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>

  <!-- Operator commands (switch, arm, disturbance): every request delivered, in order. -->
  <data_writer profile_name="event">
    <topic>
      <historyQos><kind>KEEP_ALL</kind></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="event">
    <topic>
      <historyQos><kind>KEEP_ALL</kind></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>

  <!-- Health and latency traces: a late-joining monitor or recorder gets the recent history. -->
  <data_writer profile_name="diagnostics">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="diagnostics">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability>
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>

  <!-- PX4 over the Micro XRCE-DDS Agent (rt/fmu/...; deploy/px4/README.md). The agent's writers
       (PX4's publications) are best effort, transient local, keep last with depth 1 in effect;
       PX4's readers (its subscriptions) best effort, volatile (PX4's uxrce_dds_client
       utilities.hpp). No deadline or liveliness: PX4 offers none, and a reader requesting a
       deadline would not match its writers.
       px4_out: PX4 -> companion. The companion's reader keeps 10, as "sensor" does (imu_ingest
       merges a late wake-up's batch by sample time); volatile matches the transient-local writer.
       px4_in: companion -> PX4. plant_sim's simulated PX4 reads with a short queue. -->
  <data_writer profile_name="px4_out">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>TRANSIENT_LOCAL</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="px4_out">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>10</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>
  <data_writer profile_name="px4_in">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_writer>
  <data_reader profile_name="px4_in">
    <topic>
      <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
    </topic>
    <qos>
      <reliability><kind>BEST_EFFORT</kind></reliability>
      <durability><kind>VOLATILE</kind></durability>
      <ownership><kind>SHARED</kind></ownership>
    </qos>
  </data_reader>
</profiles>
