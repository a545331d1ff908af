"""Datasheet values of the simulated rig into an estimator file (before ``boomstab identify``).

On a rig the constants ``boomstab identify`` cannot determine (spool dynamics, check and
counterbalance cartridge data, hose and dead volumes, centre leakage) come from datasheets and
drawings. The simulated rig's datasheets ARE its parameter file, so this copies those constants
from ``plant_node.yaml`` into the estimator file, each labelled as such, plus the stop-mode
choices for a centre-leaking spool with vented counterbalance cartridges. The fitted
constants get the datasheet value only as the start of the fit. Usage (repository root):
``.venv/bin/python boomstab_estimator/scripts/datasheet_from_plant.py SRC DST``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from boomstab_estimator.core.param_text import rewrite_parameters
from boomstab_sim.core.params import load_plant_params

SHEET = "not identified, datasheet value: here the simulated rig's nominal, plant_node.yaml"
START = "start of the fit, datasheet value: here the simulated rig's nominal, plant_node.yaml"


def datasheet_values() -> dict[str, tuple[Any, str]]:
    """Estimator key -> (value, comment) from the shipped plant file."""
    p = load_plant_params()
    check = p.valve_max_flow_m3s / p.check_flow_gain**2  # Pa s/m^3, (Q/K)^2 / Q at Q_max
    values: dict[str, tuple[Any, str]] = {
        'spool_wn_rad_s': (p.spool_wn_rad_s, f'rad/s, omega_n of Eq. 3 ({SHEET})'),
        'spool_zeta': (p.spool_zeta, f'1, zeta of Eq. 3 ({SHEET})'),
        'spool_full_stroke_time_s': (p.spool_full_stroke_time_s,
                                     f's, slew limit 0 -> 100 % ({START})'),
        'compensator_dp_pa': (p.compensator_dp_pa, f'Pa, P_PC of Eq. 1 ({SHEET})'),
        'meter_out_gain_ratio': (p.meter_out_gain_ratio,
                                 f'1, meter-out / meter-in gain of the spool ({SHEET})'),
        'check_flow_gain': (p.check_flow_gain,
                            f'm^3/s/sqrt(Pa), one-way valve fully open ({SHEET})'),
        'r1_pa_s_m3': (check, f'Pa s/m^3, R1: one-way valve (Q/K)^2 linearised at Q_max '
                              f'({SHEET} check_flow_gain)'),
        'r2_pa_s_m3': (check, f'Pa s/m^3, R2, as R1 ({SHEET} check_flow_gain)'),
        'cbv_flow_gain': (p.cbv_flow_gain, f'm^3/s/sqrt(Pa), K_CBV fully open ({SHEET})'),
        'cbv_piston_crack_pa': (p.cbv_piston_crack_pa, f'Pa, piston-side setting ({START})'),
        'cbv_piston_span_pa': (p.cbv_piston_span_pa, f'Pa, cracking to full open ({SHEET})'),
        'cbv_rod_crack_pa': (p.cbv_rod_crack_pa, f'Pa, rod-side setting ({START})'),
        'cbv_rod_span_pa': (p.cbv_rod_span_pa, f'Pa, cracking to full open ({SHEET})'),
        'line_volume_extend_m3': (p.work_port_volume_m3,
                                  f'm^3, valve-to-CBV hose at P_we ({SHEET} work_port_volume_m3)'),
        'line_volume_retract_m3': (p.work_port_volume_m3,
                                   f'm^3, valve-to-CBV hose at P_wr ({SHEET} '
                                   'work_port_volume_m3)'),
        'piston_dead_volume_m3': (p.piston_dead_volume_m3, f'm^3, V1min of Eq. 30 ({SHEET})'),
        'rod_dead_volume_m3': (p.rod_dead_volume_m3, f'm^3, V2 at full stroke ({SHEET})'),
    }
    if hasattr(p, 'valve_centre_leakage_m3_s_pa'):  # the circuit with metering cartridges
        from boomstab_sim.core.params import (  # noqa: PLC0415 - that plant only
            cbv_pilot_time_constant_s,
        )

        values.update({
            'valve_centre_leakage_m3_s_pa': (p.valve_centre_leakage_m3_s_pa,
                                             f'm^3/(s Pa), spool centre leakage per port to '
                                             f'tank ({SHEET})'),
            'cbv_opening_exponent': (p.cbv_opening_exponent,
                                     f'1, metering area ~ opening**n ({SHEET})'),
            'cbv_pilot_time_constant_s': (cbv_pilot_time_constant_s(p, p.cbv_piston_span_pa),
                                          f's, pilot chamber behind its damping capillary, C/G '
                                          f'({START})'),
            'cbv_rod_pilot_time_constant_s': (cbv_pilot_time_constant_s(p, p.cbv_rod_span_pa),
                                              f's, rod-side pilot chamber, C/G ({START})'),
            'cbv_port_referenced': (False, 'vented cartridges: the seed\'s Eq. 5 in gauge '
                                           'pressures, port 2 does not enter (cartridge '
                                           f'datasheet: {SHEET})'),
            'stop_after_extension_rod_source': (
                'valve_block', 'the centre leakage vents P_we after the stop, the rod-side CBV '
                               'closes and holds P2 (Eq. 25 while it is open; docs/estimator.md)'),
            'stop_after_retraction_piston_source': (
                'valve_block', 'P1 = P_we (Eq. 26) while the piston-side CBV is open, held once '
                               'it closes'),
            'stop_after_retraction_rod_source': (
                'valve_block', 'P2 = P_wr (Eq. 27) while its valve block is open, held once '
                               'it closes'),
        })
    return values


def main() -> int:
    """Rewrite DST from SRC with the datasheet values."""
    src, dst = Path(sys.argv[1]), Path(sys.argv[2])
    text = rewrite_parameters(src.read_text(encoding='utf-8'), datasheet_values())
    dst.write_text(text, encoding='utf-8')
    print(f'wrote {dst}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
