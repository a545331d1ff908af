"""The bringup's process supervision: a dying child stops the rest; no orphans are left."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from boomstab_bringup.supervisor import ChildSpec, Supervisor

SLEEPER = [sys.executable, '-c', 'import time\nprint("up", flush=True)\nwhile True: time.sleep(1)']


def alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as stat:
            return stat.read().split(') ')[1][0] != 'Z'
    except FileNotFoundError:
        return False


def wait_until(condition, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError('condition not reached in time')
        time.sleep(0.02)


def test_dying_child_is_reported_with_status_and_last_lines(tmp_path: Path) -> None:
    crash = [sys.executable, '-c',
             'import sys\nprint("estimating", flush=True)\n'
             'print("bad pressure", flush=True)\nsys.exit(3)']
    supervisor = Supervisor([ChildSpec(name='plant_node', argv=SLEEPER),
                             ChildSpec(name='estimator_node', argv=crash)], log_dir=tmp_path)
    with supervisor:
        pids = supervisor.pids
        wait_until(lambda: supervisor.poll() is not None)
        dead = supervisor.poll()
    assert dead is not None and dead.name == 'estimator_node' and dead.returncode == 3
    assert dead.last_lines == ('estimating', 'bad pressure')
    assert 'estimator_node exited with status 3' in dead.describe()
    assert not alive(pids['plant_node'])
    assert (tmp_path / 'estimator_node.log').read_text() == 'estimating\nbad pressure\n'


def test_stop_escalates_to_sigkill_for_a_child_ignoring_sigint_and_sigterm(
        tmp_path: Path) -> None:
    stubborn = [sys.executable, '-c', textwrap.dedent('''
        import signal, time
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        print("up", flush=True)
        while True: time.sleep(1)
    ''')]
    supervisor = Supervisor([ChildSpec(name='stubborn', argv=stubborn)], log_dir=tmp_path,
                            stop_timeout_s=0.5)
    supervisor.start()
    wait_until(lambda: supervisor.tail('stubborn') == ('up',))
    codes = supervisor.stop()
    assert codes == {'stubborn': -signal.SIGKILL}


def test_shell_strings_and_duplicate_names_are_rejected(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match='not a shell string'):
        ChildSpec(name='x', argv='python -c pass')
    with pytest.raises(ValueError, match='unique'):
        Supervisor([ChildSpec(name='x', argv=SLEEPER), ChildSpec(name='x', argv=SLEEPER)],
                   log_dir=tmp_path)


PARENT = textwrap.dedent('''
    import signal, sys, time
    from boomstab_bringup.supervisor import ChildSpec, Supervisor
    sleeper = [sys.executable, '-c', 'import time\\nwhile True: time.sleep(1)']
    sup = Supervisor([ChildSpec(name=f'n{i}', argv=sleeper) for i in range(3)],
                     log_dir=sys.argv[1])
    sup.start()
    if sys.argv[2] == 'graceful':
        signal.signal(signal.SIGTERM, lambda *_: (sup.stop(), sys.exit(0)))
    print(' '.join(str(p) for p in sup.pids.values()), flush=True)
    while True:
        time.sleep(0.1)
''')


@pytest.mark.parametrize(('mode', 'signum'), [('graceful', signal.SIGTERM),
                                              ('abrupt', signal.SIGKILL)])
def test_no_orphans_when_the_supervisor_is_stopped_or_killed(
        tmp_path: Path, mode: str, signum: int) -> None:
    parent = subprocess.Popen([sys.executable, '-c', PARENT, str(tmp_path), mode],
                              stdout=subprocess.PIPE, text=True)
    assert parent.stdout is not None
    pids = [int(p) for p in parent.stdout.readline().split()]
    assert len(pids) == 3 and all(alive(p) for p in pids)
    os.kill(parent.pid, signum)
    parent.wait(timeout=10)
    # SIGTERM: the supervisor stops its children; SIGKILL: the kernel's parent-death signal does.
    wait_until(lambda: not any(alive(p) for p in pids))
