"""Estimation of chamber pressures, position and x_error from work-port pressures."""
