# boomstab rig (boomstab_bringup/commands/rig.py): the estimator and the controller against a
# stand-in for the machine's drivers (rig_driver), in real time, recorded.
/boom/recorder_node:
  ros__parameters:
    topics:
      - work_port/extend/pressure sensor_msgs/msg/FluidPressure best_effort 5
      - work_port/retract/pressure sensor_msgs/msg/FluidPressure best_effort 5
      - operator/command boomstab_msgs/msg/ValveCommand reliable 10
      - valve/command boomstab_msgs/msg/ValveCommand reliable 10
      - estimate boomstab_msgs/msg/Estimate reliable 10
      - controller/state boomstab_msgs/msg/ControllerState reliable 10
      - /diagnostics diagnostic_msgs/msg/DiagnosticArray reliable 10 publishers=2  # estimator, controller
/boom/estimator_node:
  ros__parameters:
    lockstep: false           # each pair of pressures as it comes, newest commands
    pressure_qos: sensor_data # best effort, as a transducer driver publishes
/boom/controller_node:
  ros__parameters:
    lockstep: false           # each estimate answered at once with the newest operator command
    pressure_qos: sensor_data
