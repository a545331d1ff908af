"""PNG plots of one run (matplotlib, Agg back end): pressures, position, velocity."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt

from boomstab_sim.core.run_record import RunRecord

__all__ = ['plot_run']

_BAR = 1e5


def _gauge_bar(record: RunRecord, name: str) -> Sequence[float]:
    p_atm = record.plant_params.atmospheric_pressure_abs_pa
    return list((record[name] - p_atm) / _BAR)


def plot_run(record: RunRecord, out_dir: str | Path, *, label: str = '') -> list[Path]:
    """Write chamber_pressures.png, work_port_pressures.png, position.png, velocity.png.

    Args:
        record: The run.
        out_dir: Folder (created if missing).
        label: Added to every title (e.g. the controller mode).

    Returns:
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    title = f'{record.scenario.name}{" - " + label if label else ""}'
    t = record.t
    written: list[Path] = []
    panels = (
        ('chamber_pressures.png', 'chamber pressure (bar gauge)',
         (('p_chamber_piston', 'P1 piston side'), ('p_chamber_rod', 'P2 rod side')), True),
        ('work_port_pressures.png', 'work-port pressure (bar gauge)',
         (('p_work_extend', 'P_we measured'), ('p_work_retract', 'P_wr measured'),
          ('p_work_extend_true', 'P_we true'), ('p_work_retract_true', 'P_wr true')), True),
        ('position.png', 'position (mm)', (('position', 'x'),), False),
        ('velocity.png', 'velocity (mm/s)', (('velocity', 'dx/dt'),), False),
    )
    for filename, ylabel, series, is_pressure in panels:
        fig, (ax_top, ax_cmd) = plt.subplots(
            2, 1, figsize=(9, 5.5), sharex=True, gridspec_kw={'height_ratios': (3, 1)})
        for name, legend in series:
            values = _gauge_bar(record, name) if is_pressure else list(record[name] * 1e3)
            style = '--' if name.endswith('_true') else '-'
            ax_top.plot(t, values, style, linewidth=0.8, label=legend)
        ax_top.set_ylabel(ylabel)
        ax_top.set_title(title)
        ax_top.grid(True, alpha=0.3)
        ax_top.legend(loc='best', fontsize='small')
        ax_cmd.plot(t, record['u_operator'] * 100, label='operator')
        ax_cmd.plot(t, record['u_valve'] * 100, '--', label='valve')
        ax_cmd.set_ylabel('command (%)')
        ax_cmd.set_xlabel('time (s)')
        ax_cmd.grid(True, alpha=0.3)
        ax_cmd.legend(loc='best', fontsize='small')
        fig.tight_layout()
        path = out / filename
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
