<?xml version="1.0"?>
<!-- The types of apricot's robot peer (docs/bridge.md): the skills a Stretch-like robot offers
     (move, pick, place as services, and put_away, the three as one preemptible action), what it
     sees (get_world), and the fake robot's own test controls. Built with catkin. -->
<package format="2">
  <name>apricot_stretch</name>
  <version>0.2.0</version>
  <description>Skills and world of the robot behind apricot's ROS 1 bridge peer</description>
  <maintainer email="apricot@example.org">apricot</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
