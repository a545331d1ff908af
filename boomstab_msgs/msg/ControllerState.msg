# Internal state of the fuzzy gain-scheduled PD controller for one control step (diagnostics).

std_msgs/Header header  # stamp: time t_k of the step [s]; frame_id unused
float64 kp              # [1/m] scheduled proportional gain
float64 kd              # [s/m] scheduled derivative gain
float64 x_error_norm    # [1] normalised position error the scheduler used, in [-1, 1]
float64 dx_error_norm   # [1] normalised error rate the scheduler used, in [-1, 1]
float64 correction      # [1] PD correction added to the operator's command (fraction of full stroke)
float64 u_operator      # [1] operator's command, fraction of full spool stroke in [-1, 1]
float64 u_valve         # [1] command sent to the valve, fraction of full spool stroke in [-1, 1]
bool fallback           # [-] true when the output is the operator's command (input stale/degraded)
