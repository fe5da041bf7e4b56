<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults for the suspension_regen graph, used unless the user names
  a profiles file of their own (FASTRTPS_DEFAULT_PROFILES_FILE).

  A graph's processes start within a second of each other, and a participant can miss the
  initial announcements of one created at nearly the same moment; it then hears of it only at
  the next periodic announcement, 3 s later by default. More initial announcements and a
  0.5 s announcement period bring every participant in within a fraction of a second.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="suspension_regen" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
