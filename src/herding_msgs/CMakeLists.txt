cmake_minimum_required(VERSION 3.16)
project(herding_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Phase.msg"
  "msg/TeamWaypoints.msg"
  "msg/SheepCage.msg"
  "msg/CageStatus.msg"
  "msg/WheelSpeeds.msg"
  "msg/BridgeStatus.msg"
  "msg/SimulationState.msg"
  "action/Herd.action"
  "srv/DeclareHerderFailed.srv"
  DEPENDENCIES std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
