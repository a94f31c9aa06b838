# Builds apricot_stretch's types with catkin (Debian's catkin and message_generation): the
# robot's skills and world as services, and putting one object away as an action.
cmake_minimum_required(VERSION 3.7)
project(apricot_stretch)

find_package(catkin REQUIRED COMPONENTS message_generation actionlib_msgs std_msgs)

add_service_files(FILES Move.srv Pick.srv Place.srv GetWorld.srv Control.srv)
add_action_files(FILES PutAway.action)
generate_messages(DEPENDENCIES actionlib_msgs std_msgs)

catkin_package(CATKIN_DEPENDS message_runtime actionlib_msgs std_msgs)
