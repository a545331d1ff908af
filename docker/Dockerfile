# boomstab on ROS 2 Jazzy with real rclpy. Build from the repository root:
#   docker build -f docker/Dockerfile -t boomstab:jazzy .
# Run the closed loop (bringup starts plant, estimator and controller, records a bag):
#   docker run --rm -v "$PWD/out:/out" boomstab:jazzy
# or each node in its own container: docker compose -f docker/compose.yaml up
#
# The steps below are the ones tests/colcon runs on a machine without ROS (see docs/interop.md):
# rosdep keys (test_colcon_rosdep_keys.py), the pip list (test_colcon_dockerfile.py) and this
# colcon build line, which tests/colcon runs with --packages-ignore boomstab_msgs added.
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_BREAK_SYSTEM_PACKAGES=1 \
    PIP_NO_CACHE_DIR=1 \
    PYTHONUNBUFFERED=1

WORKDIR /ws
COPY . /ws/src/boomstab

# The package.xml dependencies (apt packages, ROS packages) through rosdep.
RUN apt-get update \
    && rosdep update --rosdistro "$ROS_DISTRO" \
    && rosdep install --from-paths src --ignore-src --rosdistro "$ROS_DISTRO" -y \
    && rm -rf /var/lib/apt/lists/*

# What rosdep has no key for, from PyPI at the versions the test suite runs with.
RUN python3 -m pip install -r src/boomstab/docker/requirements-pip.txt

# Build the workspace (boomstab_msgs through rosidl, the Python packages with ament_python).
RUN source "/opt/ros/$ROS_DISTRO/setup.bash" \
    && colcon build --event-handlers console_direct-

ENV BOOMSTAB_MIDDLEWARE=rclpy
ENTRYPOINT ["/ws/src/boomstab/docker/entrypoint.sh"]
CMD ["ros2", "run", "boomstab_bringup", "bringup", "--backend", "rclpy", "--out", "/out"]
