<?xml version="1.0"?>
<!-- The services of apricot's robot peer (docs/bridge.md): the skills a Stretch-like robot offers
     (move, pick, place), what it sees (get_world), and the fake robot's own test controls. -->
<package format="2">
  <name>apricot_stretch</name>
  <version>0.1.0</version>
  <description>Skills and world of the robot behind apricot's ROS 1 bridge peer</description>
  <maintainer email="apricot@example.org">apricot</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
</package>
