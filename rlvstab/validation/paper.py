"""The reference paper's published numbers, in one place.

Validation (``docs/validation.md``), the terminal summary of ``rlvstab simulate`` and the
report compare rlvstab's results with these values; nothing else types a paper number in.
Units are those of the indicators they sit beside (``*_pct`` per cent, ``*_kpa`` kPa,
``*_kw_m2`` kW/m^2, ``*_mps`` m/s, ``*_m`` m, ``*_s`` s, ``*_deg`` degrees).

The heat-flux unit printed as "kW/cm^2" in the paper's Table 4 is a typo for kW/m^2
(Sutton-Graves, Eq. 20, with k_H = 1.74e-4 in SI gives W/m^2).
"""

from __future__ import annotations

__all__ = ["TABLE4", "TABLE4_PUBLISHED", "LAUNCH", "RECOVERY_TEXT", "TRIM_335S",
           "TRIM_CORNERS", "TRIM_TIMES_S", "FIG8", "CLOSED_LOOP", "MONTECARLO"]

#: Table 4: nominal launch and recovery indicators (perfect attitude, no wind).
TABLE4: dict[str, dict[str, float]] = {
    "launch": {"propellant_burnt_pct": 90.3, "max_q_kpa": 53.0, "max_heat_flux_kw_m2": 51.7},
    "drl": {"propellant_burnt_pct": 4.98, "max_q_kpa": 44.8, "max_heat_flux_kw_m2": 89.1,
            "touchdown_vz_mps": 0.39, "touchdown_vxy_mps": 1.24, "touchdown_rxy_m": 0.01,
            "propellant_margin_pct": 4.7},
    "rtls": {"propellant_burnt_pct": 9.60, "max_q_kpa": 11.2, "max_heat_flux_kw_m2": 15.3,
             "touchdown_vz_mps": 1.34, "touchdown_vxy_mps": 1.19, "touchdown_rxy_m": 0.08,
             "propellant_margin_pct": 0.1},
    "events": {"separation_altitude_m": 51e3, "apogee_altitude_m": 74e3, "apogee_mach": 5.3,
               "reignition_s": 288.0},
}

#: Table 4 as printed (strings keep the published precision): key -> column -> text.
TABLE4_PUBLISHED: dict[str, dict[str, str]] = {
    "propellant_burnt_pct": {"Launch": "90.3", "DRL": "4.98", "RTLS": "9.60"},
    "max_q_kpa": {"Launch": "53.0", "DRL": "44.8", "RTLS": "11.2"},
    "max_heat_flux_kw_m2": {"Launch": "51.7", "DRL": "89.1", "RTLS": "15.3"},
    "touchdown_vz_mps": {"DRL": "0.39", "RTLS": "1.34"},
    "touchdown_vxy_mps": {"DRL": "1.24", "RTLS": "1.19"},
    "touchdown_rxy_m": {"DRL": "0.01", "RTLS": "0.08"},
}

#: Launch facts of Sec. V.A (DRL ascent, no wind).
LAUNCH: dict[str, float] = {
    "propellant_burnt_at_meco_pct": 90.3,
    "separation_time_s": 112.0,
    "separation_altitude_m": 51e3,
    "apogee_altitude_m": 74e3,
    "apogee_mach": 5.3,
    "max_q_kpa": 53.0,
    "max_heat_flux_kw_m2": 51.7,
    "max_alpha_deg": 5.0,          # "< 5 deg", near t = 10 s
    "max_alpha_time_s": 10.0,
    "reignition_s": 288.0,
}

#: The paper's wording where the value is approximate (``~``, ``about``).
RECOVERY_TEXT: dict[str, str] = {"rtls_propellant_margin_pct": "about 0.1"}

#: Trim key points at maximum recovery Q-alpha (t = 335 s, Fig. 15b).
TRIM_335S: dict[str, float] = {
    "fin_only_no_wind_deg": 22.0, "split_tvc_deg": 10.0, "split_fin_deg": 16.4,
    "max_wind_fins_only_mps": 16.0, "max_wind_fixed_fin_tvc_mps": 12.0,
    "max_wind_both_mps": 29.0}

#: Corner cases of Fig. 16: (mu_alpha scale, mu_f scale) -> published key points.
TRIM_CORNERS: dict[tuple[float, float], dict[str, float]] = {
    (1.0, 0.7): {"max_wind_both_mps": 25.0, "max_wind_fixed_fin_tvc_mps": 15.0},
    (1.3, 1.0): {"max_wind_both_mps": 23.0}}

#: The paper's trim times: re-ignition and maximum recovery Q-alpha (Figs. 15a/15b).
TRIM_TIMES_S: dict[str, float] = {"reignition_s": 288.0, "max_recovery_q_alpha_s": 335.0}

#: Fig. 8a/8b statements of Sec. IV.A (qualitative, as worded in the paper).
FIG8: dict[str, str] = {
    "unstable_first_half": "open-loop unstable until theta > 90 deg (~200 s)",
    "marginal": "[200, 270] and [320, 350]",
    "fin_launch": "very little impact during launch",
    "ratio": "mu_alpha' << mu_alpha (fins stabilise)",
    "mf_pos": "mu_f < 0 after the flip",
    "cover": "always, except exo-atmospheric",
    "worst_gm": "~300 s (re-entry, re-ignition)",
    "worst_pm": "~300 s",
    "flags": "-",
    "kd": "constant",
    "kp_peak": "-",
    "unstable": "none",
}

#: Closed-loop facts of Sec. V.B and Table 3.
CLOSED_LOOP: dict[str, float | str] = {
    "tvc_peak_ascent_deg": 2.0,
    "pointing_error_ascent": "small",
    "fin_at_max_recovery_q_alpha_deg": 22.0,   # the trim of Fig. 13 at 335 s
    "fin_peak_limit_deg": 35.0,                # Table 3 fin range
    "mode_sequence": "TVC, open loop, fins+thr, thr, fins/TVC",
}

#: Monte-Carlo campaign of Sec. V.A / Fig. 12 (DRL, severe wind).
MONTECARLO: dict[str, float | str] = {
    "runs": 1000,
    "landed": "all landed (Fig. 12)",
    "touchdown_rxy_3sigma_m": 0.1,
    "speed_threshold_mps": 3.5,
    "above_threshold_pct_max": 1.0,     # "< 1 %" of the runs above 3.5 m/s
}
