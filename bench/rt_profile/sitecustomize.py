"""Per-process CPU accounting for bench_realtime.py (on PYTHONPATH only in the bench's runs).

With ``BOOMSTAB_RT_PROFILE_DIR`` set, every Python process started under it writes, at exit,
``<dir>/<module>-<pid>.json`` (CPU seconds, wall seconds since start). With
``BOOMSTAB_RT_PROFILE=cprofile`` and ``BOOMSTAB_RT_PROFILE_NODE`` naming modules (comma
separated, e.g. ``boomstab_estimator.estimator_node``), those processes also run under cProfile
and write
``<dir>/<module>-<pid>.prof``. Nothing happens without the variables.
"""

from __future__ import annotations

import atexit
import json
import os
import sys
import time

_DIR = os.environ.get('BOOMSTAB_RT_PROFILE_DIR', '')


def _module() -> str:
    argv = list(getattr(sys, 'orig_argv', sys.argv))
    if '-m' in argv[1:]:
        return argv[argv.index('-m') + 1]
    return os.path.basename(argv[1] if len(argv) > 1 else argv[0])


if _DIR:
    _started_wall = time.monotonic()
    _name = _module()
    _base = os.path.join(_DIR, f'{_name}-{os.getpid()}')
    _profiler = None
    if (os.environ.get('BOOMSTAB_RT_PROFILE') == 'cprofile'
            and _name in os.environ.get('BOOMSTAB_RT_PROFILE_NODE', '').split(',')):
        import cProfile

        _profiler = cProfile.Profile(time.process_time)  # CPU time: waits and preemption excluded
        _profiler.enable()

    def _write() -> None:
        if _profiler is not None:
            _profiler.disable()
            _profiler.dump_stats(_base + '.prof')
        usage = os.times()
        with open(_base + '.json', 'w', encoding='utf-8') as handle:
            json.dump({'module': _name, 'cpu_s': usage.user + usage.system,
                       'user_s': usage.user, 'system_s': usage.system,
                       'wall_s': time.monotonic() - _started_wall}, handle)

    atexit.register(_write)
