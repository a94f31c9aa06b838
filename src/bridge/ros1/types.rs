//! The ROS types the peer speaks, generated at build time by roslibrust from their definitions:
//! `ros/apricot_stretch` (the robot's services and the `PutAway` action with its goal, result and
//! feedback messages) and the few standard ones they need, vendored in `ros/vendor` with ROS's
//! own text so that their md5sums are ROS's (std_srvs/Trigger, std_msgs/Header,
//! actionlib_msgs/GoalID, GoalStatus and GoalStatusArray).

#![allow(clippy::all, missing_docs, non_snake_case, non_camel_case_types, dead_code)]

roslibrust::generate_ros_types!(
    "ros/apricot_stretch",
    "ros/vendor/std_srvs",
    "ros/vendor/std_msgs",
    "ros/vendor/actionlib_msgs"
);
