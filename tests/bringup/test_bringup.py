"""The bringup with the real nodes: a complete lockstep bag, failures, signals, no orphans."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from domain_ids import fresh_domain_id  # type: ignore[import-not-found]
from rosbags.rosbag2 import Reader

from boomstab_middleware.typestore import get_typestore

STEP_TOPICS = ['/clock', '/boom/work_port/extend/pressure', '/boom/work_port/retract/pressure',
               '/boom/operator/command', '/boom/valve/command', '/boom/estimate',
               '/boom/controller/state', '/boom/truth/chamber/piston/pressure',
               '/boom/truth/chamber/rod/pressure', '/boom/truth/boom_state']
NODES = ('recorder_node', 'estimator_node', 'controller_node', 'plant_node')

SCENARIO = """\
name: short_paper_shape
duration_s: {duration}
command:
  - {{t: 0.0, u: 0.0}}
  - {{t: 0.05, u: 1.0}}
  - {{t: {stop1}, u: 0.0}}
  - {{t: {retract}, u: -1.0}}
  - {{t: {stop2}, u: 0.0}}
"""


def scenario_file(tmp_path: Path, duration: float) -> Path:
    path = tmp_path / 'scenario.yaml'
    path.write_text(SCENARIO.format(duration=duration, stop1=round(0.4 * duration, 3),
                                    retract=round(0.6 * duration, 3),
                                    stop2=round(0.8 * duration, 3)))
    return path


def start_bringup(tmp_path: Path, duration: float, *extra: str) -> subprocess.Popen[str]:
    argv = [sys.executable, '-m', 'boomstab_bringup.bringup', '--scenario',
            str(scenario_file(tmp_path, duration)), '--out', str(tmp_path / 'out'),
            '--domain-id', str(fresh_domain_id()), *extra]
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def node_pids(parent: int) -> dict[str, int]:
    """The node processes the bringup ``parent`` started (its children, by module name)."""
    pids = {}
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / 'stat').read_text().rsplit(') ', 1)[1].split()[1])
            args = (entry / 'cmdline').read_bytes().decode(errors='replace').split('\0')
        except (OSError, IndexError, ValueError):
            continue
        if ppid != parent:
            continue
        name = next((arg for arg in args if arg.startswith('boomstab_')), '').rsplit('.', 1)[-1]
        if name in NODES:
            pids[name] = int(entry.name)
    return pids


def alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as stat:
            return stat.read().split(') ')[1][0] != 'Z'
    except FileNotFoundError:
        return False


def wait_for(condition, timeout: float, what: str, proc: subprocess.Popen[str] | None = None):
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f'{what}: the bringup ended first ({proc.returncode}): '
                                 f'{proc.communicate()[1]}')
        if time.monotonic() > deadline:
            raise AssertionError(f'{what}: not within {timeout} s')
        time.sleep(0.05)


def recorder_progress(out: Path) -> float:
    log = out / 'logs' / 'recorder_node.log'
    found = re.findall(r'progress t=([0-9.]+)', log.read_text()) if log.exists() else []
    return float(found[-1]) if found else -1.0


def bag_counts(bag: Path) -> dict[str, int]:
    with Reader(bag) as reader:
        return {c.topic: c.msgcount for c in reader.connections}


def clock_stamps(bag: Path) -> list[int]:
    with Reader(bag) as reader:
        conn = next(c for c in reader.connections if c.topic == '/clock')
        return [t for _, t, _ in reader.messages([conn])]


@pytest.mark.slow
def test_lockstep_bag_holds_every_published_message_with_a_cpu_hog(tmp_path: Path) -> None:
    hog = subprocess.Popen([sys.executable, '-c', 'while True: pass'])
    try:
        proc = start_bringup(tmp_path, 0.5, '--controller', 'fuzzy_pd')
        stdout, stderr = proc.communicate(timeout=240)
    finally:
        hog.kill()
        hog.wait()
    assert proc.returncode == 0, stderr
    out = tmp_path / 'out'
    counts = bag_counts(out / 'bag')
    plant_log = (out / 'logs' / 'plant_node.log').read_text()
    published_steps = int(re.search(r'(\d+) steps in ', plant_log)[1])
    assert published_steps == 501
    # Every step topic: one message per step, each of them in the bag.
    assert {topic: counts[topic] for topic in STEP_TOPICS} == dict.fromkeys(
        STEP_TOPICS, published_steps)
    assert clock_stamps(out / 'bag') == [k * 1_000_000 for k in range(published_steps)]
    # /diagnostics: every node's periodic message (period 1 s of sim time: t = 0) and the
    # plant's final one.
    typestore = get_typestore()
    with Reader(out / 'bag') as reader:
        conn = next(c for c in reader.connections if c.topic == '/diagnostics')
        names = sorted(typestore.deserialize_cdr(raw, conn.msgtype).status[0].name.split(':')[0]
                       for _, _, raw in reader.messages([conn]))
    assert names == ['/boom/controller_node', '/boom/estimator_node', '/boom/plant_node',
                     '/boom/plant_node']
    metrics = json.loads((out / 'metrics.json').read_text())
    assert metrics['controller'] == 'fuzzy_pd' and metrics['bringup']['samples'] == 501
    assert {'events', 'final_position_m', 'max_abs_valve_command'} <= set(metrics)
    assert 'recorded into' in stdout


@pytest.mark.slow
def test_sigkilled_recorder_is_reported_and_reindexed_losing_at_most_a_second(
        tmp_path: Path) -> None:
    out = tmp_path / 'out'
    proc = start_bringup(tmp_path, 30.0, '--controller', 'off')
    try:
        wait_for(lambda: recorder_progress(out) >= 0.6, 180, 'recorder progress 0.6 s', proc)
        pids = node_pids(proc.pid)
        os.kill(pids['recorder_node'], signal.SIGKILL)
        _stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 1
    assert 'recorder_node killed by signal SIGKILL' in stderr
    assert 'reindexed' in stderr
    plant_log = (out / 'logs' / 'plant_node.log').read_text()
    published = int(re.search(r'interrupted after (\d+) steps', plant_log)[1])
    stamps = clock_stamps(out / 'bag')
    assert stamps == [k * 1_000_000 for k in range(len(stamps))]
    lost_s = (published - len(stamps)) * 1e-3
    assert 0 <= lost_s <= 1.0, f'lost {lost_s} s'
    print(f'SIGKILLed recorder: published {published} steps, recovered {len(stamps)}, '
          f'lost {lost_s:.3f} s')
    assert not any(alive(pid) for pid in pids.values())


@pytest.mark.slow
def test_dying_node_stops_the_rest_and_the_bag_is_closed(tmp_path: Path) -> None:
    out = tmp_path / 'out'
    proc = start_bringup(tmp_path, 30.0, '--controller', 'pd')
    try:
        wait_for(lambda: recorder_progress(out) >= 0.2, 180, 'recorder progress 0.2 s', proc)
        pids = node_pids(proc.pid)
        assert set(pids) == set(NODES)
        os.kill(pids['estimator_node'], signal.SIGKILL)
        _stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 1
    assert 'estimator_node killed by signal SIGKILL; its last output:' in stderr
    assert (out / 'bag' / 'metadata.yaml').exists()  # closed by the recorder itself
    assert bag_counts(out / 'bag')['/clock'] > 200
    assert not any(alive(pid) for pid in pids.values())
    assert not (out / 'metrics.json').exists()


@pytest.mark.slow
@pytest.mark.parametrize(('signum', 'status'), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_stops_everything_cleanly(tmp_path: Path, signum: int, status: int) -> None:
    out = tmp_path / 'out'
    proc = start_bringup(tmp_path, 30.0, '--controller', 'off')
    try:
        wait_for(lambda: recorder_progress(out) >= 0.1, 180, 'recorder progress 0.1 s', proc)
        pids = node_pids(proc.pid)
        proc.send_signal(signum)
        _stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == status, stderr
    assert f'stopped by {signal.Signals(signum).name}' in stderr
    assert (out / 'bag' / 'metadata.yaml').exists()
    assert not any(alive(pid) for pid in pids.values())


@pytest.mark.slow
def test_killed_bringup_leaves_no_orphans(tmp_path: Path) -> None:
    out = tmp_path / 'out'
    proc = start_bringup(tmp_path, 30.0, '--controller', 'off')
    try:
        wait_for(lambda: recorder_progress(out) >= 0.1, 180, 'recorder progress 0.1 s', proc)
        pids = node_pids(proc.pid)
        assert set(pids) == set(NODES)
        proc.kill()
        proc.wait(timeout=10)
        # The kernel's parent-death signal (SIGTERM) ends every node.
        wait_for(lambda: not any(alive(pid) for pid in pids.values()), 30, 'nodes gone')
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)


@pytest.mark.slow
def test_lockstep_plant_reports_its_progress_each_second_of_plant_time(tmp_path: Path) -> None:
    proc = start_bringup(tmp_path, 2.2, '--controller', 'off')
    _stdout, stderr = proc.communicate(timeout=240)
    assert proc.returncode == 0, stderr
    plant_log = (tmp_path / 'out' / 'logs' / 'plant_node.log').read_text()
    progress = re.findall(r'progress: plant time ([0-9.]+) of ([0-9.]+) s \(step (\d+) of (\d+)\)',
                          plant_log)
    assert progress == [('1.000', '2.200', '1000', '2200'), ('2.000', '2.200', '2000', '2200')]
    assert int(re.search(r'(\d+) steps in ', plant_log)[1]) == 2201  # the summary still last
