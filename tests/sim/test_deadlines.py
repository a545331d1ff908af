"""Deadline accounting of the real-time loop, driven by made-up wall times (no real clock)."""

from __future__ import annotations

import math

import pytest

from boomstab_sim.core.deadlines import (
    DeadlineAccount,
    DeadlineSummary,
    format_summary_line,
    parse_summary_line,
    percentile,
)

DT = 1e-3  # s, the 1 kHz period
US = 1e-6  # s per microsecond


def run(latencies_us: list[float | None], *, publish_lag_us: float = 10.0,
        now_s: float | None = None) -> DeadlineSummary:
    """Periods on an exact 1 ms schedule; period k answered latencies_us[k] after publishing."""
    account = DeadlineAccount(period_s=DT)
    answers = []
    for k, latency in enumerate(latencies_us):
        due = k * DT
        published = due + publish_lag_us * US
        account.start_period(k, due_s=due, published_s=published)
        if latency is not None:
            answers.append((published + latency * US, k))
    for received, k in sorted(answers):
        account.command_received(k, received_s=received)
    end = (len(latencies_us) + 0.5) * DT  # half a period after the last one ended
    return account.summary(now_s=end if now_s is None else now_s)


def test_every_command_in_time_is_no_miss() -> None:
    summary = run([200.0] * 100)
    assert summary.periods == 100
    assert summary.misses == 0
    assert summary.unanswered == 0
    assert summary.miss_fraction == 0.0
    assert summary.latency_p50_s == pytest.approx(200 * US)
    assert summary.latency_max_s == pytest.approx(200 * US)


def test_a_command_after_the_end_of_its_period_is_a_miss_with_its_latency() -> None:
    # Published 10 us into the period: 989 us of latency is in time, 991 us is not.
    summary = run([989.0, 991.0, 500.0, 2500.0])
    assert summary.periods == 4
    assert summary.misses == 2
    assert summary.late_received == 2
    assert summary.unanswered == 0
    assert summary.latency_max_s == pytest.approx(2500 * US)
    assert summary.miss_fraction == pytest.approx(0.5)


def test_the_deadline_is_the_end_of_the_period_as_scheduled_not_as_published() -> None:
    # The plant published 900 us late: a 200 us answer comes after the period's end, a
    # 50 us one before it.
    summary = run([200.0, 50.0], publish_lag_us=900.0)
    assert (summary.misses, summary.late_received) == (1, 1)
    assert summary.latency_p50_s == pytest.approx(50 * US)


def test_a_command_that_never_comes_is_a_miss_and_unanswered() -> None:
    summary = run([100.0, None, 100.0, None])
    assert (summary.periods, summary.misses, summary.unanswered) == (4, 2, 2)
    assert summary.late_received == 0


def test_a_period_still_open_is_not_counted() -> None:
    # Period 2 ends at 3 ms; at 2.5 ms it counts neither as answered nor as missed.
    open_answered = run([100.0, 100.0, 100.0], now_s=2.5e-3)
    assert (open_answered.periods, open_answered.misses) == (2, 0)
    open_waiting = run([100.0, 100.0, None], now_s=2.5e-3)
    assert (open_waiting.periods, open_waiting.misses, open_waiting.unanswered) == (2, 0, 0)
    ended = run([100.0, 100.0, None], now_s=3.2e-3)
    assert (ended.periods, ended.misses, ended.unanswered) == (3, 1, 1)


def test_unknown_or_repeated_stamps_are_unexpected() -> None:
    account = DeadlineAccount(period_s=DT)
    account.start_period(0, due_s=0.0, published_s=0.0)
    account.command_received(0, received_s=1e-4)
    account.command_received(0, received_s=2e-4)  # a second answer for period 0
    account.command_received(7, received_s=3e-4)  # a period never started
    summary = account.summary(now_s=1.0)
    assert (summary.periods, summary.misses, summary.unexpected) == (1, 0, 2)
    assert summary.latency_max_s == pytest.approx(1e-4)


def test_a_slipped_schedule_counts_each_period_from_its_own_due_time() -> None:
    # The plant overran period 0 and took step 1 at 2.5 ms (the schedule slips, no catch-up).
    account = DeadlineAccount(period_s=DT)
    account.start_period(0, due_s=0.0, published_s=0.0)
    account.command_received(0, received_s=0.4e-3)
    account.start_period(1, due_s=2.5e-3, published_s=2.5e-3)
    account.command_received(1, received_s=3.4e-3)
    summary = account.summary(now_s=3.6e-3)
    assert (summary.periods, summary.misses) == (2, 0)
    assert summary.slipped_periods == 1
    assert summary.slip_s == pytest.approx(1.5e-3)
    assert run([100.0] * 10).slipped_periods == 0  # an exact schedule does not slip


def test_periods_must_follow_one_another() -> None:
    account = DeadlineAccount(period_s=DT)
    account.start_period(3, due_s=0.0, published_s=0.0)
    with pytest.raises(ValueError, match='started after period 3'):
        account.start_period(3, due_s=1e-3, published_s=1e-3)
    with pytest.raises(ValueError, match='before period 3 ended'):
        account.start_period(4, due_s=0.5e-3, published_s=0.5e-3)
    with pytest.raises(ValueError, match='before it was due'):
        account.start_period(4, due_s=2e-3, published_s=1.5e-3)


@pytest.mark.parametrize('bad', [0.0, -1e-3, math.inf, math.nan])
def test_bad_period_is_a_clear_error(bad: float) -> None:
    with pytest.raises(ValueError, match='period_s'):
        DeadlineAccount(period_s=bad)


def test_periods_past_the_horizon_stay_unanswered_and_late_answers_are_unexpected() -> None:
    account = DeadlineAccount(period_s=DT, horizon_periods=3)
    for k in range(10):
        account.start_period(k, due_s=k * DT, published_s=k * DT)
    account.command_received(0, received_s=9.5e-3)  # forgotten: 10 periods late
    account.command_received(8, received_s=9.5e-3)  # late but within the horizon
    summary = account.summary(now_s=10.5e-3)
    assert summary.periods == 10
    assert summary.misses == 10
    assert summary.unanswered == 9
    assert summary.unexpected == 1
    assert summary.late_received == 1
    assert len(account._pending) <= 4  # bounded memory


def test_nearest_rank_percentiles() -> None:
    values = [float(v) for v in range(1, 101)]  # 1..100
    assert percentile(values, 50.0) == 50.0
    assert percentile(values, 99.0) == 99.0
    assert percentile(values, 100.0) == 100.0
    assert percentile(values, 0.0) == 1.0
    assert math.isnan(percentile([], 50.0))
    with pytest.raises(ValueError, match='p: must be in'):
        percentile(values, 101.0)
    # One slow command in 100 is the p99; two in 100 are above it.
    assert run([100.0] * 99 + [5000.0]).latency_p99_s == pytest.approx(100 * US)
    assert run([100.0] * 98 + [5000.0] * 2).latency_p99_s == pytest.approx(5000 * US)


def test_no_commands_gives_nan_latencies_and_all_misses() -> None:
    summary = run([None] * 5)
    assert (summary.periods, summary.misses) == (5, 5)
    assert math.isnan(summary.latency_p50_s) and math.isnan(summary.latency_max_s)
    assert DeadlineAccount(period_s=DT).summary(now_s=0.0).miss_fraction == 0.0


def test_summary_line_round_trips() -> None:
    summary = run([100.0, 2000.0, None, 333.3])
    line = format_summary_line(summary)
    assert line.startswith('deadlines: ')
    assert parse_summary_line(line) == summary
    assert parse_summary_line('fault: gap 0.1 s 3 steps') is None
    with pytest.raises(ValueError, match='malformed'):
        parse_summary_line('deadlines: periods=3')
    nan_line = format_summary_line(run([None]))
    parsed = parse_summary_line(nan_line)
    assert parsed is not None and math.isnan(parsed.latency_p99_s)
    assert summary.as_dict()['miss_fraction'] == pytest.approx(0.5)
