# boomstab replay --topics FILE: where a bag keeps the estimator's inputs (and the truth used
# for accuracy.json). This file is the built-in default (the bringup's topics under /boom);
# copy it and change the entries for a bag recorded by somebody else. Every key is optional.
#
# An entry is a topic name, or {topic, field, type, scale, offset}:
#   field   dotted path of the value in the message; default by type: FluidPressure
#           fluid_pressure, boomstab_msgs/ValveCommand command, std_msgs/Float64 data
#   type    the message type the bag must have on that topic (checked), default: any
#   scale, offset   value_SI = field * scale + offset, e.g. bar gauge -> Pa absolute:
#           scale 1.0e5 (Pa/bar), offset 101325.0 (Pa, standard atmosphere)
inputs:
  p_work_extend: {topic: /boom/work_port/extend/pressure}    # Pa absolute
  p_work_retract: {topic: /boom/work_port/retract/pressure}  # Pa absolute
  u_operator: {topic: /boom/operator/command}  # [1] fraction of full spool stroke
  u_valve: {topic: /boom/valve/command}        # [1] fraction of full spool stroke
truth:
  p_chamber_piston: {topic: /boom/truth/chamber/piston/pressure}  # Pa absolute
  p_chamber_rod: {topic: /boom/truth/chamber/rod/pressure}        # Pa absolute
  position: {topic: /boom/truth/boom_state, field: position}      # m
output:
  estimate: /boom/replay/estimate        # where the replayed estimates are written
  recorded_estimate: /boom/estimate      # a live estimate to compare with, if recorded
