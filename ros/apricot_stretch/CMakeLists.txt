# Builds the service types of apricot's robot peer with catkin (Debian's `catkin`,
# `ros-message-generation`): the Python and C++ types a real robot's adapter node uses. The
# bridge itself generates the same types with roslibrust, and .ci/run checks that both agree.
cmake_minimum_required(VERSION 3.7)
project(apricot_stretch)

find_package(catkin REQUIRED COMPONENTS message_generation)

add_service_files(
  FILES
  Control.srv
  GetWorld.srv
  Move.srv
  Pick.srv
  Place.srv
)
generate_messages()

catkin_package(CATKIN_DEPENDS message_runtime)
