"""Attitude trim under wind, Eqs. (56)-(57), key points of Fig. 15b and the corner cases of
Fig. 16 (Sec. V.B).

The package is split along what the analysis mixes:

- :mod:`~rlvstab.analysis.trim.conditions`: the flight condition at one time
  (:class:`FlightCondition`, :func:`condition_at`, :func:`default_trim_times`);
- :mod:`~rlvstab.analysis.trim.balance`: the terms of the moment balance, Eqs. (56)-(57), and
  its closed-form solutions (:func:`tvc_for_fin`, :func:`fin_for_tvc`);
- :mod:`~rlvstab.analysis.trim.curves`: trim loci over a wind grid (Figs. 15-16);
- :mod:`~rlvstab.analysis.trim.keypoints`: the key points (1)-(5) of Fig. 15b;
- :mod:`~rlvstab.analysis.trim.corners`: the +-30 % corner grid of Fig. 16 and
  :func:`analyse_trim`, the whole analysis at one condition;
- :mod:`~rlvstab.analysis.trim.sweep`: Q alpha under constant winds (Fig. 14).

Every public name is re-exported here (``from rlvstab.analysis.trim import analyse_trim``).
"Not trimmable" is a result (NaN in arrays, ``None`` in dictionaries), never an error.
"""

from rlvstab.analysis.trim.balance import (
    _terms_scale,  # noqa: F401  (used by the tests)
    aero_term,
    fin_for_tvc,
    fin_term,
    perturbed_alpha,
    signed_c_n,
    trim_residual,
    tvc_for_fin,
    tvc_term,
)
from rlvstab.analysis.trim.conditions import (
    DEG,
    FlightCondition,
    condition_at,
    default_trim_times,
    reignition_time,
    wrap_pi,
)
from rlvstab.analysis.trim.corners import (
    NAMED_CORNERS,
    CornerCase,
    TrimAnalysis,
    analyse_trim,
    corner_cases,
)
from rlvstab.analysis.trim.curves import TrimCurves, trim_curves
from rlvstab.analysis.trim.keypoints import (
    TVC_KEYS,
    WIND_FIELDS,
    KeyPoints,
    key_point_text,
    key_points,
)
from rlvstab.analysis.trim.sweep import QAlphaSweep, q_alpha_wind_sweep

__all__ = [
    "FlightCondition", "TrimCurves", "KeyPoints", "CornerCase", "TrimAnalysis",
    "perturbed_alpha", "signed_c_n", "aero_term", "tvc_term", "fin_term", "trim_residual",
    "tvc_for_fin", "fin_for_tvc", "trim_curves", "key_points", "corner_cases", "analyse_trim",
    "NAMED_CORNERS", "QAlphaSweep", "q_alpha_wind_sweep", "default_trim_times",
    "condition_at", "wrap_pi", "DEG", "reignition_time", "key_point_text", "WIND_FIELDS",
    "TVC_KEYS",
]
