# recorder_node (boomstab_bringup/recorder_node.py): what the bringup records of the closed loop.
# Topic specs: "<topic> <type> [reliable|best_effort] [depth] [step]" -- relative names resolve
# against the namespace (/boom); reliability and depth are the QoS the publisher offers
# (written to metadata.yaml as offered_qos_profiles); "step" = one stamped message per lockstep
# step, used for the progress the plant's recorder_window_steps waits on.
/boom/recorder_node:   # fully qualified: rcl applies a bare "recorder_node" only outside a namespace
  ros__parameters:
    bag_path: ""            # bag folder to create; the bringup passes -p bag_path:=<out>/bag
    flush_period_s: 0.5     # [s] of message time and of wall time held only in memory: the
                            #     most a SIGKILL can lose (issue 6 allows 1 s)
    report_period_s: 0.25   # [s] wall time between progress lines on stdout (terminal display)
    match_timeout_s: 20.0   # [s] wall time to wait for a publisher on every topic before
                            #     reporting ready anyway (Fast DDS matches on a 1 s heartbeat)
    progress_topic: recorder/progress   # rosgraph_msgs/Clock, newest step fully written
    topics:
      - /clock rosgraph_msgs/msg/Clock reliable 10 step
      - work_port/extend/pressure sensor_msgs/msg/FluidPressure reliable 10 step
      - work_port/retract/pressure sensor_msgs/msg/FluidPressure reliable 10 step
      - operator/command boomstab_msgs/msg/ValveCommand reliable 10 step
      - valve/command boomstab_msgs/msg/ValveCommand reliable 10 step
      - estimate boomstab_msgs/msg/Estimate reliable 10 step
      - controller/state boomstab_msgs/msg/ControllerState reliable 10 step
      - truth/chamber/piston/pressure sensor_msgs/msg/FluidPressure reliable 10 step
      - truth/chamber/rod/pressure sensor_msgs/msg/FluidPressure reliable 10 step
      - truth/boom_state boomstab_msgs/msg/BoomState reliable 10 step
      - /diagnostics diagnostic_msgs/msg/DiagnosticArray reliable 10 publishers=3  # one per node
