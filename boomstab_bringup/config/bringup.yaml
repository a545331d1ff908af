# What the bringup (boomstab_bringup/bringup.py) sets on the nodes, on top of each node's own
# shipped parameter file; the bringup passes both with --params-file, this one last.
# The scenario file, the controller mode and lockstep/real time come from its command line.
/boom/plant_node:   # fully qualified: rcl applies a bare "plant_node" only outside a namespace
  ros__parameters:
    recorder_window_steps: 5   # [steps] run at most 5 control steps (5 ms of sim time) ahead of
                               # what the recorder has written: fewer than the history depth of
                               # the publishers (10, ROS default QoS), so a slow recorder makes
                               # the loop wait instead of losing samples (reasoning)
    recorder_timeout_s: 30.0   # [s] wall clock without recorder progress before the plant gives
                               # up waiting for it (reasoning: far above a healthy step, ~3 ms)
