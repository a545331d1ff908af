# Output of the pressure-only state estimator (seed paper, Section 4) for one sample time.
# Inputs were only the two work-port pressures and the valve commands.

# Operating mode detected from the pressures and the command.
uint8 REST=0                   # no command, boom at rest
uint8 EXTENSION=1              # cylinder extending
uint8 RETRACTION=2             # cylinder retracting
uint8 STOP_AFTER_EXTENSION=3   # command returned to zero after an extension
uint8 STOP_AFTER_RETRACTION=4  # command returned to zero after a retraction

std_msgs/Header header     # stamp: sample time t_k [s]; frame_id unused
uint8 mode                 # [-] one of the mode constants above
float64 p_chamber_piston   # [Pa] absolute, estimated piston-side chamber pressure
float64 p_chamber_rod      # [Pa] absolute, estimated rod-side chamber pressure
float64 x_hat              # [m] estimated cylinder stroke position
float64 v_hat              # [m/s] estimated cylinder velocity, positive extends
float64 x_ideal            # [m] stroke position an ideal rigid boom would have
float64 x_error            # [m] high-passed position error x_ideal - x_hat (seed Eq. 37)
float64 dx_error           # [m/s] time derivative of x_error
float64 x_error_norm       # [1] x_error normalised to [-1, 1] for the fuzzy scheduler
float64 dx_error_norm      # [1] dx_error normalised to [-1, 1] for the fuzzy scheduler
bool degraded              # [-] true when the estimate must not be used for control
uint32 rejected_samples    # [-] count of input samples rejected (NaN, out of range) since start
