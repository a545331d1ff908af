from __future__ import annotations

import math

from boomstab_estimator.core.modes import EstimatorMode, ModeTracker, ModeTrackerSettings

SETTINGS = ModeTrackerSettings(command_deadband=0.01, valve_deadband=0.01,
                               rest_settle_time_s=0.5,
                               rest_steady_band_pa=0.5e5, rest_fast_filter_rad_s=50.0,
                               rest_slow_filter_rad_s=5.0)


def run(tracker, commands, *, dt=1e-3, pressure=lambda t: (80e5, 3e5), t0=0.0):
    modes = []
    for k, u in enumerate(commands):
        t = t0 + k * dt
        modes.append(tracker.update(t, u, *pressure(t), dt if k or t0 else 0.0))
    return modes


def test_starts_at_rest_and_follows_the_command_sign():
    tracker = ModeTracker(SETTINGS)
    assert run(tracker, [0.0])[-1] == EstimatorMode.REST
    assert run(tracker, [0.5])[-1] == EstimatorMode.EXTENSION
    assert run(tracker, [-0.3])[-1] == EstimatorMode.RETRACTION
    assert run(tracker, [0.005])[-1] == EstimatorMode.STOP_AFTER_RETRACTION


def test_stop_remembers_the_previous_motion_then_rests_when_settled_and_steady():
    tracker = ModeTracker(SETTINGS)
    modes = run(tracker, [1.0] * 100 + [0.0] * 1000)
    assert modes[99] == EstimatorMode.EXTENSION
    assert modes[100] == EstimatorMode.STOP_AFTER_EXTENSION
    assert modes[100 + 498] == EstimatorMode.STOP_AFTER_EXTENSION  # before the settle time
    assert modes[-1] == EstimatorMode.REST
    assert tracker.last_motion == EstimatorMode.EXTENSION
    assert tracker.stop_mode_equations() == EstimatorMode.STOP_AFTER_EXTENSION


def test_oscillating_pressures_delay_rest_and_a_disturbance_leaves_it():
    tracker = ModeTracker(SETTINGS)
    def ringing(t):
        return 80e5 + 20e5 * math.sin(100 * t) * math.exp(-2.0 * t), 3e5

    modes = run(tracker, [-1.0] + [0.0] * 3000, pressure=ringing)
    first_rest = modes.index(EstimatorMode.REST)
    assert first_rest > 1000  # well after the 0.5 s settle time: still ringing then
    assert set(modes[1:first_rest]) == {EstimatorMode.STOP_AFTER_RETRACTION}
    kicked = run(tracker, [0.0] * 200, pressure=lambda t: (120e5, 3e5), t0=3.001)
    assert kicked[-1] == EstimatorMode.STOP_AFTER_RETRACTION


def test_a_valve_held_open_at_zero_command_is_no_rest():
    tracker = ModeTracker(SETTINGS)
    # Before any operator motion a controller opens the valve (retract side): that is a motion.
    assert tracker.update(0.0, 0.0, 80e5, 3e5, 0.0, valve_opening=-0.2) == (
        EstimatorMode.STOP_AFTER_RETRACTION)
    assert tracker.last_motion == EstimatorMode.RETRACTION
    modes = [tracker.update(k * 1e-3, 0.0, 80e5, 3e5, 1e-3, valve_opening=0.05)
             for k in range(1, 2000)]
    assert EstimatorMode.REST not in modes  # the valve keeps moving the boom
    modes = [tracker.update(2.0 + k * 1e-3, 0.0, 80e5, 3e5, 1e-3, valve_opening=0.0)
             for k in range(1000)]
    assert modes[400] == EstimatorMode.STOP_AFTER_RETRACTION  # settle time restarted
    assert modes[-1] == EstimatorMode.REST
