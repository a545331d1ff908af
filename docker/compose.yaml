# The three nodes of the closed loop as separate containers on one DDS domain, with real rclpy
# (rmw_fastrtps_cpp, the Jazzy default). From the repository root:
#   docker compose -f docker/compose.yaml up --build --abort-on-container-exit
# ROS_DOMAIN_ID (default 42) can be set in the environment; every service uses the same one.
# The plant runs the scenario in lockstep: it waits until the estimator and controller have
# matched, and stops (ending the run with --abort-on-container-exit) when the scenario is over.
name: boomstab

x-node: &node
  image: boomstab:jazzy
  build:
    context: ..
    dockerfile: docker/Dockerfile
  environment:
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-42}
    ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET   # the compose network, not only each container
    BOOMSTAB_MIDDLEWARE: rclpy
    FASTDDS_BUILTIN_TRANSPORTS: UDPv4       # containers share no /dev/shm: no SHM transport
  networks: [boomstab]

services:
  plant:
    <<: *node
    command: [ros2, run, boomstab_sim, plant_node, --ros-args, -r, __ns:=/boom,
              --params-file, /ws/install/boomstab_sim/share/boomstab_sim/config/plant_node.yaml]
  estimator:
    <<: *node
    command: [ros2, run, boomstab_estimator, estimator_node, --ros-args, -r, __ns:=/boom,
              --params-file,
              /ws/install/boomstab_estimator/share/boomstab_estimator/config/estimator_node.yaml]
  controller:
    <<: *node
    command: [ros2, run, boomstab_controller, controller_node, --ros-args, -r, __ns:=/boom,
              --params-file,
              /ws/install/boomstab_controller/share/boomstab_controller/config/controller_node.yaml]

networks:
  boomstab: {}
