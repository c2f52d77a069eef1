<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant discovery timing for the simulated setup (bringup and the launch file
  set FASTRTPS_DEFAULT_PROFILES_FILE to this file when neither it nor FASTDDS_DEFAULT_PROFILES_FILE
  is set and the RMW is Fast DDS; see docs/nodes.md, "Discovery").

  Why: a node that is busy for a second after creating its participant (importing, loading the
  model, compiling or loading kernels: the controller's warm-up) saw the nodes already running only
  1.2-1.6 s later in 9 of 22 tries on the 2-core machine with Fast DDS's defaults (5 initial
  announcements 0.1 s apart, then one every 3 s), and bringup's controller got its reference up to
  2.9 s after being ready.  Ten initial announcements cover such a start-up, and an announcement every
  0.5 s bounds any later miss.  Only the participant announcements change (a few hundred bytes
  per participant and period); QoS, transports and everything else keep the defaults.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="ddarm_idic_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </leaseAnnouncement>
          <initialAnnouncements>
            <count>10</count>
            <period>
              <sec>0</sec>
              <nanosec>100000000</nanosec>
            </period>
          </initialAnnouncements>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
