"""Fuzzy gain-scheduled PD controller (core/) and its ROS 2 node (controller_node)."""
