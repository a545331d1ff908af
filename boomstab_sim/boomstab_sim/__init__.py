"""Hydraulic excavator boom plant (core/) and its ROS 2 node (plant_node)."""
