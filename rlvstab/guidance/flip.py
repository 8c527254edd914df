"""Constant-rate flip-over manoeuvres (Sec. III.A): pitch changes at a constant rate."""

from __future__ import annotations

import math

__all__ = ["boostback_schedule", "flip_pitch", "flip_duration_s"]


def flip_pitch(t_s: float, t_start_s: float, theta_start_rad: float, theta_end_rad: float,
               rate_radps: float) -> float:
    """Pitch reference of a constant-rate flip-over.

    ``theta(t) = theta_start + sgn(theta_end - theta_start) * rate * (t - t_start)``,
    held at ``theta_start`` before ``t_start`` and at ``theta_end`` once reached.

    Parameters
    ----------
    t_s : float
        Time, s.
    t_start_s : float
        Start of the manoeuvre, s.
    theta_start_rad, theta_end_rad : float
        Initial and final pitch, rad.
    rate_radps : float
        Pitch rate magnitude, rad/s (> 0).

    Returns
    -------
    float
        Pitch reference, rad.
    """
    if t_s <= t_start_s:
        return theta_start_rad
    d = theta_end_rad - theta_start_rad
    step = rate_radps * (t_s - t_start_s)
    if step >= abs(d):
        return theta_end_rad
    return theta_start_rad + math.copysign(step, d)


def flip_duration_s(theta_start_rad: float, theta_end_rad: float, rate_radps: float) -> float:
    """Duration of a constant-rate flip-over, s."""
    return abs(theta_end_rad - theta_start_rad) / rate_radps


def boostback_schedule(t_flip_s: float, theta_start_rad: float, theta_end_rad: float,
                       flip_rate_radps: float, burn_s: float,
                       burn_in_flip: bool = False) -> tuple[float, float, float, float]:
    """Times of the RTLS boostback (Sec. III.A): fast flip-over, then the burn.

    Parameters
    ----------
    t_flip_s : float
        Start of the fast flip-over, s.
    theta_start_rad, theta_end_rad : float
        Pitch at the start of the flip and of the burn (boostback attitude), rad.
    flip_rate_radps : float
        Flip rate, rad/s (> 0).
    burn_s : float
        Burn duration, s.
    burn_in_flip : bool
        False (the paper's sequence): the burn starts when the flip ends.  True: the burn
        starts with the flip, which is then flown on the engine's TVC (closed loop).

    Returns
    -------
    (t_flip, t_burn, t_flip_end, t_burn_end) : tuple of float
        Start of the flip, start of the burn, end of the flip, end of the burn, s.
    """
    t_flip_end = t_flip_s + flip_duration_s(theta_start_rad, theta_end_rad, flip_rate_radps)
    t_burn = t_flip_s if burn_in_flip else t_flip_end
    return t_flip_s, t_burn, t_flip_end, t_burn + burn_s
