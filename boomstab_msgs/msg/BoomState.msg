# Simulated plant truth, for evaluation and plots only. No node may use it for control.

std_msgs/Header header  # stamp: simulation time t_k [s]; frame_id unused
float64 position        # [m] cylinder stroke position
float64 velocity        # [m/s] cylinder velocity, positive extends
float64 spool_position  # [1] valve spool position, fraction of full stroke in [-1, 1]
