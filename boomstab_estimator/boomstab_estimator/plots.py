"""PNG plots of the estimator against the plant truth (matplotlib, Agg back end).

Like the seed's Figures 6-7 (estimated vs measured chamber pressure), plus the position and
the oscillation estimate. The functions take plain arrays (SI units, Pa absolute) so any
recorder can call them; :func:`plot_estimator_run` unpacks a run record with ``t``,
``signals`` (plant truth) and ``estimator`` (estimate) mappings, as
``boomstab_sim.core.run_record.RunRecord`` has.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt
import numpy as np
import numpy.typing as npt

__all__ = ['plot_chamber_pressures', 'plot_estimator_run', 'plot_identification',
           'plot_oscillation', 'plot_position']

_BAR = 1e5
ATMOSPHERIC_PA = 101325.0  # Pa abs, gauge reference of the plots (standard atmosphere)


def _save(fig: Any, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_chamber_pressures(
    t: npt.ArrayLike,
    *,
    p_chamber_piston_estimate: npt.ArrayLike,
    p_chamber_piston_true: npt.ArrayLike,
    p_chamber_rod_estimate: npt.ArrayLike,
    p_chamber_rod_true: npt.ArrayLike,
    out_dir: str | Path,
    p_work_extend: npt.ArrayLike | None = None,
    p_work_retract: npt.ArrayLike | None = None,
    title: str = '',
) -> list[Path]:
    """Write estimator_p_chamber_piston.png (Fig. 6) and estimator_p_chamber_rod.png (Fig. 7).

    Args:
        t: Time (s).
        p_chamber_piston_estimate: P1 hat (Pa abs).
        p_chamber_piston_true: P1 truth (Pa abs).
        p_chamber_rod_estimate: P2 hat (Pa abs).
        p_chamber_rod_true: P2 truth (Pa abs).
        out_dir: Folder (created if missing).
        p_work_extend: Optional measured P_we (Pa abs), drawn faintly for reference.
        p_work_retract: Optional measured P_wr (Pa abs).
        title: Prefix of the titles (e.g. the scenario name).

    Returns:
        The two files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    time = np.asarray(t, dtype=np.float64)
    panels = (
        ('estimator_p_chamber_piston.png', 'P1 piston side (Fig. 6)', p_chamber_piston_true,
         p_chamber_piston_estimate, p_work_extend, 'P_we'),
        ('estimator_p_chamber_rod.png', 'P2 rod side (Fig. 7)', p_chamber_rod_true,
         p_chamber_rod_estimate, p_work_retract, 'P_wr'),
    )
    written = []
    for filename, name, truth, estimate, port, port_name in panels:
        truth_bar = (np.asarray(truth, dtype=np.float64) - ATMOSPHERIC_PA) / _BAR
        estimate_bar = (np.asarray(estimate, dtype=np.float64) - ATMOSPHERIC_PA) / _BAR
        fig, (ax, ax_err) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True,
                                         gridspec_kw={'height_ratios': (3, 1)})
        if port is not None:
            ax.plot(time, (np.asarray(port, dtype=np.float64) - ATMOSPHERIC_PA) / _BAR,
                    color='0.7', linewidth=0.6, label=f'{port_name} measured')
        ax.plot(time, truth_bar, linewidth=0.9, label='true')
        ax.plot(time, estimate_bar, '--', linewidth=0.9, label='estimated')
        ax.set_ylabel('pressure (bar gauge)')
        ax.set_title(f'{title + ": " if title else ""}{name}, estimated vs true')
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize='small')
        error = estimate_bar - truth_bar
        rmse = float(np.sqrt(np.mean(error**2))) if error.size else float('nan')
        ax_err.plot(time, error, linewidth=0.7, color='tab:red')
        ax_err.set_ylabel('error (bar)')
        ax_err.set_xlabel('time (s)')
        ax_err.set_title(f'RMSE {rmse:.2f} bar', fontsize='small')
        ax_err.grid(True, alpha=0.3)
        written.append(_save(fig, out / filename))
    return written


def plot_position(
    t: npt.ArrayLike,
    *,
    x_hat: npt.ArrayLike,
    position_true: npt.ArrayLike,
    x_ideal: npt.ArrayLike,
    out_dir: str | Path,
    title: str = '',
) -> Path:
    """Write estimator_position.png: x_hat, true x and x_ideal (mm), and x_hat - x."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    time = np.asarray(t, dtype=np.float64)
    estimate = np.asarray(x_hat, dtype=np.float64) * 1e3
    truth = np.asarray(position_true, dtype=np.float64) * 1e3
    fig, (ax, ax_err) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True,
                                     gridspec_kw={'height_ratios': (3, 1)})
    ax.plot(time, truth, linewidth=0.9, label='x true')
    ax.plot(time, estimate, '--', linewidth=0.9, label='x_hat (Eqs. 32-34)')
    ax.plot(time, np.asarray(x_ideal, dtype=np.float64) * 1e3, ':', linewidth=0.9,
            label='x_ideal (Eq. 35)')
    ax.set_ylabel('position (mm)')
    ax.set_title(f'{title + ": " if title else ""}position, estimated vs true')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize='small')
    ax_err.plot(time, estimate - truth, linewidth=0.7, color='tab:red')
    ax_err.set_ylabel('x_hat - x (mm)')
    ax_err.set_xlabel('time (s)')
    ax_err.grid(True, alpha=0.3)
    return _save(fig, out / 'estimator_position.png')


def plot_oscillation(
    t: npt.ArrayLike,
    *,
    x_error: npt.ArrayLike,
    dx_error: npt.ArrayLike,
    out_dir: str | Path,
    x_error_norm: npt.ArrayLike | None = None,
    dx_error_norm: npt.ArrayLike | None = None,
    title: str = '',
) -> Path:
    """Write estimator_oscillation.png: high-passed x_error (mm) and dx_error (mm/s)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    time = np.asarray(t, dtype=np.float64)
    rows = 3 if x_error_norm is not None and dx_error_norm is not None else 2
    fig, axes = plt.subplots(rows, 1, figsize=(9, 2.4 * rows + 1), sharex=True)
    axes[0].plot(time, np.asarray(x_error, dtype=np.float64) * 1e3, linewidth=0.7)
    axes[0].set_ylabel('x_error (mm)')
    axes[0].set_title(f'{title + ": " if title else ""}oscillation estimate (Eq. 37, '
                      'high-passed)')
    axes[1].plot(time, np.asarray(dx_error, dtype=np.float64) * 1e3, linewidth=0.7)
    axes[1].set_ylabel('dx_error (mm/s)')
    if rows == 3:
        axes[2].plot(time, np.asarray(x_error_norm, dtype=np.float64), linewidth=0.7,
                     label='x_error norm')
        axes[2].plot(time, np.asarray(dx_error_norm, dtype=np.float64), linewidth=0.7,
                     label='dx_error norm')
        axes[2].set_ylabel('normalised')
        axes[2].set_ylim(-1.05, 1.05)
        axes[2].legend(loc='best', fontsize='small')
    axes[-1].set_xlabel('time (s)')
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return _save(fig, out / 'estimator_oscillation.png')


def plot_estimator_run(record: Any, out_dir: str | Path, *, title: str = '') -> list[Path]:
    """All estimator plots of a run record (``t``, ``signals`` truth, ``estimator`` estimate).

    Returns an empty list when the record has no estimator signals.
    """
    estimate: Mapping[str, Any] = record.estimator
    truth: Mapping[str, Any] = record.signals
    if not estimate:
        return []
    t = record.t
    written = plot_chamber_pressures(
        t, p_chamber_piston_estimate=estimate['p_chamber_piston'],
        p_chamber_piston_true=truth['p_chamber_piston'],
        p_chamber_rod_estimate=estimate['p_chamber_rod'],
        p_chamber_rod_true=truth['p_chamber_rod'], out_dir=out_dir,
        p_work_extend=truth.get('p_work_extend'), p_work_retract=truth.get('p_work_retract'),
        title=title)
    written.append(plot_position(t, x_hat=estimate['x_hat'], position_true=truth['position'],
                                 x_ideal=estimate['x_ideal'], out_dir=out_dir, title=title))
    written.append(plot_oscillation(t, x_error=estimate['x_error'],
                                    dx_error=estimate['dx_error'], out_dir=out_dir,
                                    x_error_norm=estimate.get('x_error_norm'),
                                    dx_error_norm=estimate.get('dx_error_norm'), title=title))
    return written


def plot_identification(
    t: npt.ArrayLike,
    *,
    measured: Mapping[str, npt.ArrayLike],
    estimated: Mapping[str, npt.ArrayLike],
    start: Mapping[str, npt.ArrayLike] | None = None,
    path: str | Path,
    title: str = '',
) -> Path:
    """One PNG of a commissioning fit: P1, P2 and x, measured against estimated.

    Args:
        t: Time (s).
        measured: ``p_chamber_piston``, ``p_chamber_rod`` (Pa abs), ``position`` (m).
        estimated: The estimator with the identified constants: ``p_chamber_piston``,
            ``p_chamber_rod``, ``x_hat``.
        start: Optional, the same with the start constants (drawn dotted).
        path: PNG file to write (its folder is created).
        title: Figure title.
    """
    time = np.asarray(t, dtype=np.float64)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(4, 1, figsize=(10, 10.5), sharex=True)
    panels = (('p_chamber_piston', 'p_chamber_piston', 'P1 piston side [bar gauge]'),
              ('p_chamber_rod', 'p_chamber_rod', 'P2 rod side [bar gauge]'))
    for ax, (truth_key, est_key, label) in zip(axes[:2], panels, strict=True):
        if start is not None:
            ax.plot(time, (np.asarray(start[est_key]) - ATMOSPHERIC_PA) / _BAR,
                    color='tab:blue', lw=0.7, ls=':', label='estimated (start values)')
        ax.plot(time, (np.asarray(measured[truth_key]) - ATMOSPHERIC_PA) / _BAR, color='k',
                lw=1.0, label='measured')
        ax.plot(time, (np.asarray(estimated[est_key]) - ATMOSPHERIC_PA) / _BAR, color='tab:red',
                lw=0.9, label='estimated (identified)')
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc='best', fontsize=8)
    x_true = np.asarray(measured['position']) * 1e3
    x_est = np.asarray(estimated['x_hat']) * 1e3
    axes[2].plot(time, x_true, color='k', lw=1.0, label='measured')
    axes[2].plot(time, x_est, color='tab:red', lw=0.9, label='estimated (identified)')
    axes[2].set_ylabel('position x [mm]')
    axes[2].grid(True, alpha=0.3)
    axes[2].legend(loc='best', fontsize=8)
    axes[3].plot(time, x_est - x_true, color='tab:red', lw=0.9, label='identified')
    if start is not None:
        axes[3].plot(time, np.asarray(start['x_hat']) * 1e3 - x_true, color='tab:blue',
                     lw=0.8, ls=':', label='start values')
    axes[3].set_ylabel('x_hat - x [mm]')
    axes[3].set_xlabel('t [s]')
    axes[3].grid(True, alpha=0.3)
    axes[3].legend(loc='best', fontsize=8)
    if title:
        axes[0].set_title(title)
    return _save(fig, out)
