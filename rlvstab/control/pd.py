"""Discrete-time PD attitude law with derivative filter (Fig. 7, Eq. 52) and roll damping
(Eq. 53), for the closed-loop simulation (10 Hz, zero-order hold).

Law of one channel (pitch or yaw), see :mod:`rlvstab.analysis.gains` for why this form
reproduces Eq. (52) exactly::

    m_ctr = k_p (theta_ref - theta) + k_d (rate_ref - theta_dot),
    rate_ref = s / (sigma_d s + 1) theta_ref        (filtered reference rate).

The filter ``x' = (theta_ref - x) / sigma_d``, ``rate_ref = (theta_ref - x) / sigma_d`` is
discretised exactly for a reference held constant over a sample:
``x[k+1] = x[k] + (1 - exp(-dt/sigma_d)) (theta_ref[k] - x[k])``.  The filter state starts
at the first reference, so there is no initial rate kick.  Angle errors are wrapped to
``(-pi, pi]``; angles are measured relative to the launch-pad frame (Sec. IV).

Everything here is scalar ``math`` (hot path, called once per control sample).
"""

from __future__ import annotations

import math

__all__ = ["wrap_angle", "pd_moment", "trim_feedforward", "PDChannel", "AttitudeController",
           "roll_damping"]


def wrap_angle(a: float) -> float:
    """Wrap an angle to ``(-pi, pi]``."""
    a = math.fmod(a + math.pi, 2.0 * math.pi)
    if a <= 0.0:
        a += 2.0 * math.pi
    return a - math.pi


def pd_moment(kp: float, kd: float, error_rad: float, rate_ref_radps: float,
              rate_radps: float) -> float:
    """The PD law of Fig. 7 (Eq. 52): ``m_ctr = k_p e + k_d (rate_ref - rate)``, 1/s^2.

    Parameters
    ----------
    kp, kd : float
        Gains (1/s^2, 1/s).
    error_rad : float
        Attitude error (reference minus measured), rad.
    rate_ref_radps, rate_radps : float
        Filtered reference rate and measured rate, rad/s.
    """
    return kp * error_rad + kd * (rate_ref_radps - rate_radps)


def trim_feedforward(mu_alpha_prime: float, e_flow_rad: float, e_ref_rad: float) -> float:
    """Specific moment that trims the reference's angle to the air flow (one channel), 1/s^2.

    Eq. (50)'s plant is ``theta'' = mu_alpha' (theta - gamma) + m_ctr`` (``gamma`` the
    air flow's direction, here base first: ``-v_air``; ``mu_alpha'`` of Eq. (33)).  Held at
    the reference ``theta_ref`` the stage needs ``m_ff = -mu_alpha' (theta_ref - gamma)``;
    in the pointing errors of the body onto the flow, ``e_flow = gamma - theta``, and onto
    the reference, ``e_ref = theta_ref - theta``, that is ``mu_alpha' (e_flow - e_ref)``,
    which does not depend on the body's own angle (a feed-forward: the loop of Eq. (52)
    and its margins are unchanged).  Added to the PD law of Eq. (52) (gains
    ``k_p = w_n^2 + mu_alpha'``) the error to a constant reference settles at 0; without it
    at ``mu_alpha' (theta_ref - gamma) / w_n^2`` beyond the reference (``mu_alpha' > 0``:
    away from the flow).

    Parameters
    ----------
    mu_alpha_prime : float
        mu_alpha' (Eq. 33) the gains were designed for, 1/s^2.
    e_flow_rad, e_ref_rad : float
        The channel's pointing errors of the body onto the air flow's direction and onto
        the reference, rad.
    """
    return mu_alpha_prime * (e_flow_rad - e_ref_rad)


def roll_damping(beta_fin_z_rad: float, phi_dot_radps: float,
                 k_phi_s: float = 0.1) -> tuple[float, float]:
    """Differential yaw-fin deflections for roll-rate damping, Eq. (53).

    Returns
    -------
    (float, float)
        ``(beta_fin3, beta_fin4) = (beta_fin_z + k_phi phi_dot, beta_fin_z - k_phi phi_dot)``.
    """
    d = k_phi_s * phi_dot_radps
    return beta_fin_z_rad + d, beta_fin_z_rad - d


class FirstOrderReference:
    """State and gain of the first-order reference filter of Fig. 7 (sigma_d).

    Exact discretisation for a reference held over a sample ``dt``:
    ``x_f[k+1] = x_f[k] + a (x_ref[k] - x_f[k])`` with ``a = 1 - exp(-dt / sigma_d)``; the
    state (``_x``) starts empty and takes the first reference (no initial rate kick).
    Base of :class:`PDChannel` (pitch angle) and
    :class:`rlvstab.control.closed_loop_law.ReferenceFilter` (pointing direction).

    Parameters
    ----------
    sigma_d_s : float
        Filter time constant, s (Fig. 7: 0.2 s).
    dt_s : float
        Sample period, s (10 Hz: 0.1 s).
    """

    __slots__ = ("sigma_d_s", "dt_s", "_a", "_x")

    def __init__(self, sigma_d_s: float = 0.2, dt_s: float = 0.1):
        if not (sigma_d_s > 0 and dt_s > 0):
            raise ValueError("sigma_d_s and dt_s must be > 0")
        self.sigma_d_s = float(sigma_d_s)
        self.dt_s = float(dt_s)
        self._a = 1.0 - math.exp(-self.dt_s / self.sigma_d_s)
        self._x = None


class PDChannel(FirstOrderReference):
    """One PD channel with the first-order reference-rate filter (mutable filter state).

    Constructed as :class:`FirstOrderReference` (``sigma_d_s``, ``dt_s``).
    """

    __slots__ = ()

    def reset(self, theta_ref: float | None = None) -> None:
        """Reset the filter (to ``theta_ref`` if given, else to the next reference)."""
        self._x = theta_ref

    def rate_ref(self, theta_ref: float) -> float:
        """Filtered reference rate at the current sample (does not advance the state)."""
        if self._x is None:
            return 0.0
        # unwrap the reference relative to the filter state (angles near +-pi)
        return wrap_angle(theta_ref - self._x) / self.sigma_d_s

    def update(self, theta_ref: float, theta: float, theta_dot: float, kp: float,
               kd: float) -> float:
        """Control output at this sample and advance the filter by one period.

        Parameters
        ----------
        theta_ref, theta : float
            Reference and measured angle, rad.
        theta_dot : float
            Measured angle rate, rad/s.
        kp, kd : float
            Gains (1/s^2, 1/s), e.g. ``GainSchedule.at(t)``.

        Returns
        -------
        float
            Specific control moment m_ctr, 1/s^2.
        """
        if self._x is None:
            self._x = theta_ref
        e = wrap_angle(theta_ref - self._x)
        rate = e / self.sigma_d_s
        u = pd_moment(kp, kd, wrap_angle(theta_ref - theta), rate, theta_dot)
        self._x = wrap_angle(self._x + self._a * e)
        return u


class AttitudeController:
    """Pitch and yaw PD channels plus roll damping, sampled at ``1/dt_s`` (ZOH).

    Parameters
    ----------
    dt_s : float
        Control period, s (default 0.1 s, 10 Hz).
    sigma_d_s : float
        Derivative filter time constant, s.
    k_phi_s : float
        Roll-damping gain of Eq. (53), s.

    Notes
    -----
    :meth:`command` may be called at any (integrator sub-)time: the channels are updated
    only when ``t_s`` reaches the next sample time, otherwise the held output is returned.
    """

    def __init__(self, dt_s: float = 0.1, sigma_d_s: float = 0.2, k_phi_s: float = 0.1):
        self.dt_s = float(dt_s)
        self.k_phi_s = float(k_phi_s)
        self.pitch = PDChannel(sigma_d_s, dt_s)
        self.yaw = PDChannel(sigma_d_s, dt_s)
        self._next_t = None
        self._held = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        """Forget the filter states and the held output."""
        self.pitch.reset()
        self.yaw.reset()
        self._next_t = None
        self._held = (0.0, 0.0, 0.0)

    def command(self, t_s: float, theta_ref: float, theta: float, theta_dot: float,
                psi_ref: float, psi: float, psi_dot: float, phi_dot: float,
                kp_pitch: float, kd_pitch: float, kp_yaw: float,
                kd_yaw: float) -> tuple[float, float, float]:
        """Held commands ``(m_ctr_pitch, m_ctr_yaw, roll_fin_differential_rad)``.

        ``roll_fin_differential_rad = k_phi phi_dot`` is added to fin 3 and subtracted from
        fin 4 (Eq. 53, see :func:`roll_damping`).
        """
        if self._next_t is None or t_s >= self._next_t - 1e-9:
            self._held = (self.pitch.update(theta_ref, theta, theta_dot, kp_pitch, kd_pitch),
                          self.yaw.update(psi_ref, psi, psi_dot, kp_yaw, kd_yaw),
                          self.k_phi_s * phi_dot)
            base = t_s if self._next_t is None else self._next_t
            self._next_t = base + self.dt_s
            while self._next_t <= t_s + 1e-9:
                self._next_t += self.dt_s
        return self._held
