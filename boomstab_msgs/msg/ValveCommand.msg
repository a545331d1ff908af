# Command to the proportional directional valve that drives the boom cylinder.
# Published by the controller (or the operator input / fallback path) once per control step;
# header.stamp is the time t_k of the pressure sample the command answers (lockstep).

# Who produced the command.
uint8 OPERATOR=0    # the operator's joystick command, passed through unchanged
uint8 CONTROLLER=1  # the controller's corrected command
uint8 FALLBACK=2    # the operator's command because the controller fell back (stale/degraded input)

std_msgs/Header header  # stamp: time t_k the command is for [s]; frame_id unused
float64 command         # [1] fraction of the full spool stroke in [-1, 1]; positive extends the cylinder
uint8 source            # [-] one of OPERATOR, CONTROLLER, FALLBACK
