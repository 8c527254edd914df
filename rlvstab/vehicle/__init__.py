"""Booster vehicle model: aerodynamics, propulsion, actuators, mass properties.

One owner per equation:

- :mod:`~rlvstab.vehicle.angles` -- aerodynamic angles alpha, beta, alpha_eff (Eqs. 12, 14,
  ``atan2`` form), scalar and array;
- :mod:`~rlvstab.vehicle.aerodynamics` -- tables, Q, aerodynamic force and moment
  (Eqs. 10-20);
- :mod:`~rlvstab.vehicle.tvc`, :mod:`~rlvstab.vehicle.fins`,
  :mod:`~rlvstab.vehicle.thrusters` -- the effectors and mu_c, mu_f (with the fin term
  ``2 S_fin (x_fin - x_CG) C_fin``), mu_t (Eqs. 21-36); :mod:`~rlvstab.vehicle.axis` the
  axis moment and the symmetric limit;
- :mod:`~rlvstab.vehicle.actuators` -- the whole booster's body force and moment (readable
  and fused), re-exporting the effector functions;
- :mod:`~rlvstab.vehicle.propulsion` -- Eq. (26) and the throttle clamp
  :func:`~rlvstab.vehicle.propulsion.clamp_thrust`;
- :mod:`~rlvstab.vehicle.mass` -- mass properties (Eqs. 37-46).
"""
