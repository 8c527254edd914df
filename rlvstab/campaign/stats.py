"""Statistics of Monte-Carlo campaigns (paper Sec. V.A, Fig. 12): pure functions on arrays.

Definitions used throughout
---------------------------
* sigma is the sample standard deviation (``ddof = 1``; 0 for a single sample).
* Touchdown speed is the total speed ``sqrt(v_z**2 + v_xy**2)`` (vertical and horizontal
  touchdown speed of the run), and "above the threshold" means strictly greater.
* The 3-sigma ellipse of a 2-D sample with covariance ``P`` has semi-axes
  ``3 sqrt(lambda_1) >= 3 sqrt(lambda_2)`` (eigenvalues of ``P``) along its eigenvectors;
  ``angle_rad`` is the angle of the major axis from the x axis, in (-pi/2, pi/2].  For a
  Gaussian it holds 1 - exp(-9/2) = 98.9 % of the samples (not the 1-D 99.7 %).
* ``touchdown_rxy_3sigma_m`` = 3 sqrt(lambda_max) of the touchdown *position* covariance:
  the 3-sigma dispersion along the worst horizontal direction, about the mean touchdown
  point (the paper's "3 sigma dispersion of 0.1 m", Fig. 12b).  The distance to the pad
  centre is reported separately (``touchdown_position.r_xy_from_pad_m``).
"""

from __future__ import annotations

import json
import math
from typing import Iterable, Mapping, Sequence

import numpy as np

__all__ = ["PERCENTILES", "distribution_stats", "covariance_ellipse", "dispersion_2d",
           "touchdown_speed", "fraction_above", "binomial_ci", "flatten_indicators",
           "summarize_runs"]

#: Percentiles reported by :func:`distribution_stats`.
PERCENTILES = (1, 5, 50, 95, 99)


def distribution_stats(values: Iterable[float], percentiles: Sequence[float] = PERCENTILES) -> dict:
    """Mean, sigma (ddof = 1), min, max and percentiles of the finite values.

    Returns
    -------
    dict
        ``{"n", "mean", "sigma", "min", "max", "p1", "p5", "p50", "p95", "p99"}``
        (None for every statistic when no value is finite).
    """
    x = np.asarray([v for v in values if v is not None], dtype=float)
    x = x[np.isfinite(x)]
    out: dict = {"n": int(x.size)}
    keys = ["mean", "sigma", "min", "max"] + [f"p{p:g}" for p in percentiles]
    if x.size == 0:
        out.update({k: None for k in keys})
        return out
    out["mean"] = float(np.mean(x))
    out["sigma"] = float(np.std(x, ddof=1)) if x.size > 1 else 0.0
    out["min"] = float(np.min(x))
    out["max"] = float(np.max(x))
    for p, v in zip(percentiles, np.percentile(x, percentiles)):
        out[f"p{p:g}"] = float(v)
    return out


def covariance_ellipse(cov, n_sigma: float = 3.0) -> dict:
    """Semi-axes and orientation of the n-sigma ellipse of a 2x2 covariance.

    Parameters
    ----------
    cov : (2, 2) array_like
        Covariance matrix (symmetric, positive semi-definite).
    n_sigma : float
        Scale of the ellipse.

    Returns
    -------
    dict
        ``semi_major``, ``semi_minor`` (n_sigma sqrt of the eigenvalues) and ``angle_rad``
        of the major axis from the first axis, in (-pi/2, pi/2].
    """
    p = np.asarray(cov, dtype=float)
    if p.shape != (2, 2) or not np.all(np.isfinite(p)):
        raise ValueError(f"need a finite 2x2 covariance, got {p!r}")
    w, v = np.linalg.eigh(0.5 * (p + p.T))
    w = np.clip(w, 0.0, None)
    major = v[:, 1]
    angle = math.atan2(major[1], major[0])
    if angle <= -math.pi / 2:
        angle += math.pi
    elif angle > math.pi / 2:
        angle -= math.pi
    return {"semi_major": float(n_sigma * math.sqrt(w[1])),
            "semi_minor": float(n_sigma * math.sqrt(w[0])), "angle_rad": float(angle)}


def dispersion_2d(xy, n_sigma: float = 3.0) -> dict:
    """Mean, sigma, covariance (ddof = 1) and n-sigma ellipse of 2-D samples ``(n, 2)``."""
    a = np.asarray(xy, dtype=float).reshape(-1, 2)
    a = a[np.all(np.isfinite(a), axis=1)]
    n = a.shape[0]
    if n == 0:
        return {"n": 0, "mean": None, "sigma": None, "covariance": None, "ellipse": None}
    cov = np.cov(a, rowvar=False, ddof=1) if n > 1 else np.zeros((2, 2))
    return {"n": int(n), "mean": a.mean(axis=0).tolist(),
            "sigma": np.sqrt(np.diag(cov)).tolist(), "covariance": cov.tolist(),
            "ellipse": covariance_ellipse(cov, n_sigma)}


def touchdown_speed(v_z_mps, v_xy_mps):
    """Total touchdown speed ``sqrt(v_z**2 + v_xy**2)``, m/s (arrays)."""
    return np.hypot(np.asarray(v_z_mps, dtype=float), np.asarray(v_xy_mps, dtype=float))


def fraction_above(values, threshold: float) -> float | None:
    """Fraction of the finite values strictly above ``threshold`` (None if there are none)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.mean(x > threshold)) if x.size else None


def binomial_ci(successes: int, trials: int, confidence: float = 0.95,
                method: str = "wilson") -> tuple[float, float] | tuple[None, None]:
    """Confidence interval of a binomial proportion.

    Parameters
    ----------
    successes, trials : int
    confidence : float
    method : {'wilson', 'exact'}
        ``'wilson'``: Wilson score interval without continuity correction, closed form
        ``(p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`` (no scipy import;
        equals ``scipy.stats.binomtest(k, n).proportion_ci(method='wilson')``).
        ``'exact'``: Clopper-Pearson, through ``scipy.stats.binomtest``.
    """
    if trials <= 0:
        return (None, None)
    k, n = int(successes), int(trials)
    if method == "wilson":
        from statistics import NormalDist
        z = NormalDist().inv_cdf(0.5 + 0.5 * confidence)
        p = k / n
        den = 1.0 + z * z / n
        centre = (p + z * z / (2 * n)) / den
        half = z / den * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n))
        return (max(0.0, centre - half), min(1.0, centre + half))
    if method == "exact":
        from scipy.stats import binomtest
        ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="exact")
        return (float(ci.low), float(ci.high))
    raise ValueError(f"unknown method {method!r}; use 'wilson' or 'exact'")


def flatten_indicators(indicators: Mapping | None, prefix: str = "") -> dict[str, float]:
    """Numeric leaves of a nested indicator dict as ``{"recovery.max_q_kpa": value}``."""
    out: dict[str, float] = {}
    if not isinstance(indicators, Mapping):
        return out
    for k, v in indicators.items():
        name = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten_indicators(v, name + "."))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            out[name] = float(v)
    return out


def _touchdown_arrays(records):
    xy, vz, vxy, rxy = [], [], [], []
    for r in records:
        td = r.get("touchdown")
        if not isinstance(td, Mapping):
            continue
        try:
            x, y = (float(c) for c in td["r_xy_m"])
            z, h = float(td["v_z_mps"]), float(td["v_xy_mps"])
        except (KeyError, TypeError, ValueError):
            continue
        if not all(math.isfinite(c) for c in (x, y, z, h)):
            continue
        xy.append((x, y))
        vz.append(z)
        vxy.append(h)
        rxy.append(math.hypot(x, y))
    return (np.asarray(xy, dtype=float).reshape(-1, 2), np.asarray(vz), np.asarray(vxy),
            np.asarray(rxy))


def summarize_runs(records: Sequence[Mapping], threshold_speed_mps: float = 3.5,
                   confidence: float = 0.95) -> dict:
    """Campaign statistics of run records (``runs.jsonl`` lines), independent of order.

    Touchdown statistics use the runs with a finite touchdown state (a crash has one; a
    run that failed with an error has none); ``touchdown_runs`` counts them.

    Returns
    -------
    dict
        ``runs, landed, failed, landed_fraction, landed_fraction_ci, touchdown_runs,
        touchdown_position, touchdown_velocity, touchdown_rxy_3sigma_m,
        threshold_speed_mps, touchdown_speed_above_threshold_fraction,
        touchdown_speed_above_3p5_fraction, propellant_burnt_pct, max_q_kpa,
        max_heat_flux_kw_m2, indicators, errors, model_versions``; ``model_versions``
        counts the distinct ``model`` values the runs report (an optional fingerprint of
        the physics inputs; more than 1 means the campaign mixes model versions, e.g.
        after resuming with edited data files).
    """
    recs = sorted(records, key=lambda r: int(r["run"]))
    n = len(recs)
    landed = sum(1 for r in recs if r.get("landed") is True)
    failed = [r for r in recs if r.get("error")]
    lo, hi = binomial_ci(landed, n, confidence, "wilson")
    xy, vz, vxy, rxy = _touchdown_arrays(recs)
    speed = touchdown_speed(vz, vxy)
    pos = dispersion_2d(xy, 3.0)
    vel = dispersion_2d(np.column_stack([vxy, vz]) if vz.size else np.empty((0, 2)), 3.0)
    rxy_3s = pos["ellipse"]["semi_major"] if pos["ellipse"] else None

    flat = [flatten_indicators(r.get("indicators")) for r in recs]
    names = sorted({k for f in flat for k in f})
    ind = {k: distribution_stats([f.get(k) for f in flat]) for k in names}

    def pick(leaf):
        return {k.split(".")[0]: v for k, v in ind.items()
                if k.endswith("." + leaf) and k.count(".") == 1}

    models = {json.dumps(r["model"], sort_keys=True) for r in recs if r.get("model") is not None}
    errors: dict[str, int] = {}
    for r in failed:
        errors[str(r["error"])] = errors.get(str(r["error"]), 0) + 1
    return {
        "runs": n,
        "landed": landed,
        "failed": len(failed),
        "landed_fraction": landed / n if n else None,
        "landed_fraction_ci": {"confidence": confidence, "method": "wilson",
                               "low": lo, "high": hi},
        "touchdown_runs": int(speed.size),
        "touchdown_position": {
            "mean_m": pos["mean"], "sigma_m": pos["sigma"], "covariance_m2": pos["covariance"],
            "ellipse_3sigma": (None if pos["ellipse"] is None else
                               {"semi_major_m": pos["ellipse"]["semi_major"],
                                "semi_minor_m": pos["ellipse"]["semi_minor"],
                                "angle_rad": pos["ellipse"]["angle_rad"]}),
            "r_xy_from_pad_m": distribution_stats(rxy)},
        "touchdown_velocity": {
            "v_z_mps": distribution_stats(vz), "v_xy_mps": distribution_stats(vxy),
            "speed_mps": distribution_stats(speed),
            "covariance_vxy_vz_m2ps2": vel["covariance"]},
        "touchdown_rxy_3sigma_m": rxy_3s,
        "threshold_speed_mps": float(threshold_speed_mps),
        "touchdown_speed_above_threshold_fraction": fraction_above(speed, threshold_speed_mps),
        "touchdown_speed_above_3p5_fraction": fraction_above(speed, 3.5),
        "propellant_burnt_pct": pick("propellant_burnt_pct"),
        "max_q_kpa": pick("max_q_kpa"),
        "max_heat_flux_kw_m2": pick("max_heat_flux_kw_m2"),
        "indicators": ind,
        "errors": dict(sorted(errors.items(), key=lambda kv: (-kv[1], kv[0]))[:20]),
        "model_versions": len(models),
    }
