<?xml version="1.0"?>
<!-- tf2_msgs/TFMessage only (the message of /tf and /tf_static), generated at set-up by
     tools/ros2_tf2_msgs.sh because no wheel of tf2_msgs exists; the definition is ROS 2's. -->
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>tf2_msgs/TFMessage, generated for quadctl's ROS 2 bridge</description>
  <maintainer email="quadctl@example.org">quadctl</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
