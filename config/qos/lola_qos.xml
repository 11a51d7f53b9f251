<?xml version="1.0" encoding="UTF-8" ?>
<!--
  QoS of the LOLA walking control bus (Fast DDS 2.9), loaded explicitly by every process
  (components/bus); the launcher sets SKIP_DEFAULT_XML_FILE=1 so no stray
  DEFAULT_FASTRTPS_PROFILES.xml changes it. Why each setting (see DESIGN.md section 3):
  - participant lease 2 s, announcements every 0.5 s, the same in every process: the 20 s
    default hides a killed peer for 20 s; a lease shorter than the announcement flaps.
  - data-sharing OFF everywhere: a dead data-sharing reader can block a writer, and its
    segment files outlive a SIGKILL.
  - UDPv4 only by default, no shared-memory transport (`--transport shm` picks it): in the
    fault suite a SIGKILLed reader's shared-memory port stalled its writers for ~1 s when the
    respawned process took the port over (observer killed: a 1 s gap in joint commands and a
    fall, 2 of 10), a restarted process could lose its data for good (eProsima/Fast-DDS#4728,
    fixed after 2.9), and on this VM UDP costs less CPU (133 % vs 150 % for the realtime
    graph). The bus round trip is about the same (idle probe: SHM p50 97 / p99 141 us, UDP
    104 / 187 us). README "Numbers".
  - deadline on writer AND reader: a reader-only deadline never matches the default
    (infinite) writer deadline.
  - liveliness AUTOMATIC with a 1 s lease on the streams, so a SIGKILLed writer is noticed
    by its readers within ~1 s (the participant lease removes it after 2 s anyway).
  - heartbeat period 20 ms on every reliable writer (default 3 s): a sample the transport
    dropped (a full shared-memory port on a loaded machine) is repaired within ~20 ms, not 3 s
    (by when a KEEP_LAST history has dropped it: a lost tick, a stalled lockstep loop).
  Profile names are referenced from components/bus/include/lola/bus/topics.hpp.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>lola.udpv4</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- Default participant: UDPv4 only (no shared memory; header comment). -->
    <participant profile_name="lola.participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>lola.udpv4</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Builtin transports: shared memory between processes of one host, UDPv4 otherwise
         (`--transport shm`; the bus probe measures both). -->
    <participant profile_name="lola.participant.shm">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- 1 kHz streams (device/state, device/command, control/joint_command, sensors,
         estimate, sim/truth): RELIABLE, KEEP_LAST 8, VOLATILE, deadline 5 ms. -->
    <data_writer profile_name="lola.stream">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <!-- Lockstep / recording reader of a stream: every sample, none lost. -->
    <data_reader profile_name="lola.stream">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <!-- Realtime controller reader of a stream: acts on the newest sample, judges
         staleness by its tick; a retransmission would only deliver old data. -->
    <data_reader profile_name="lola.stream.latest">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><sec>0</sec><nanosec>5000000</nanosec></period></deadline>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Best-effort pair, the reference the bus probe compares the stream profile against. -->
    <data_writer profile_name="lola.best_effort">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="lola.best_effort">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- sim/truth (and recorders): RELIABLE with a deep history, so that a recorder that
         stalls for up to 10 s of sim time loses no tick: a lockstep run's log and metrics
         must be complete to compare equal. 2000 was not enough on a 2-core machine busy with
         builds (a scenario player 2102 ticks behind). Memory: up to 10000 samples. -->
    <data_writer profile_name="lola.record">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10000</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>10000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>10000</max_samples_per_instance>
          <allocated_samples>2000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="lola.record">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>10000</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>10000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>10000</max_samples_per_instance>
          <allocated_samples>2000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- State that a restarted consumer needs at once (plan, control/modification,
         sim/control): RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1. -->
    <data_writer profile_name="lola.latched">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="lola.latched">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- user/command: every command kept and delivered once, also to a late planner. -->
    <data_writer profile_name="lola.command">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="lola.command">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>1000</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Events that must all arrive but need not reach late joiners (stabilizer, sim/push). -->
    <data_writer profile_name="lola.event">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="lola.event">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- health: keyed by component name, the latest report per component, also for a
         monitor that starts later. -->
    <data_writer profile_name="lola.health">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="lola.health">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
