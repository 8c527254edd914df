"""``rlvstab vehicle``: load and validate a vehicle file and print its summary.

Prints the masses, CG and inertia at lift-off, at MECO and after separation (Eqs. 37-46),
the actuator limits (the recovery throttle range beside the ascent profile's lift-off and
peak thrust), the effectiveness coefficients' geometry and the aero tables' ranges;
``--json PATH`` also writes the configuration and the summary as JSON (atomic write).
The summary is :func:`rlvstab.studies.vehicle.summary`.
"""

from __future__ import annotations

from rlvstab.errors import ConfigError

NAME = "vehicle"
HELP = "validate a vehicle file and print its mass, inertia, actuator and aero summary"
DESCRIPTION = ("Load and validate a vehicle TOML file (default: the embedded reference "
               "booster), print masses, CG and inertia at lift-off, MECO and after "
               "separation, actuator limits and aero-table ranges.")

def add_arguments(parser) -> None:
    """Add the command's options: ``--vehicle``, ``--json``, ``--meco-fraction``."""
    from rlvstab.cli import add_vehicle_argument
    from rlvstab.studies.vehicle import MECO_PROPELLANT_FRACTION  # not at start-up
    add_vehicle_argument(parser)
    parser.add_argument("--json", metavar="PATH", default=None,
                        help="also write the configuration and summary as JSON to PATH")
    parser.add_argument("--meco-fraction", metavar="F", type=float,
                        default=MECO_PROPELLANT_FRACTION,
                        help="propellant fraction left at MECO, in [0, 1] (default: 0.097, "
                             "the paper's 90.3%% burnt)")


def ascent_thrust(mission: str = "drl") -> dict:
    """Lift-off and peak thrust of a mission's ascent profile (Fig. 6), N.

    The vehicle's ``engine.thrust_min_n``/``thrust_max_n`` bound the recovery throttle
    only; the ascent follows the mission's thrust table.
    """
    from rlvstab.missions import load_mission
    a = load_mission(mission).ascent
    i = int(a.thrust_n.argmax())
    return {"mission": mission, "lift_off_thrust_n": float(a.thrust_n[0]),
            "peak_thrust_n": float(a.thrust_n[i]), "peak_t_s": float(a.time_s[i])}


def _print_summary(vehicle, s: dict, ascent: dict) -> None:
    print(f"vehicle: {vehicle.name}")
    print(f"file:    {vehicle.source}")
    print(f"hash:    {vehicle.input_hash[:16]}")
    print()
    hdr = (f"{'state':<20} {'propellant kg':>13} {'mass kg':>10} {'x_cg m':>8} "
           f"{'J_axial kg m2':>14} {'J_lateral kg m2':>16}")
    print(hdr)
    print("-" * len(hdr))
    for label, r in s["mass_properties"].items():
        print(f"{label:<20} {r['propellant_kg']:>13.1f} {r['mass_kg']:>10.1f} "
              f"{r['x_cg_m']:>8.3f} {r['j_axial_kgm2']:>14.0f} {r['j_lateral_kgm2']:>16.0f}")
    a = s["actuators"]
    print()
    print("actuators")
    print(f"  engine      recovery throttle range {a['thrust_range_n'][0] / 1e3:g}-"
          f"{a['thrust_range_n'][1] / 1e3:g} kN (boostback {a['boostback_thrust_n'] / 1e3:g}"
          f" kN), Isp {vehicle.engine.isp_s:g} s")
    print(f"              ascent ({ascent['mission']} profile): "
          f"{ascent['lift_off_thrust_n'] / 1e3:.0f} kN at lift-off, peak "
          f"{ascent['peak_thrust_n'] / 1e3:.0f} kN at t = {ascent['peak_t_s']:g} s")
    print(f"  TVC         +/-{a['tvc_max_deg']:g} deg, pivot x = {a['x_pvp_m']:g} m")
    print(f"  fins        4 x {a['fin_area_m2']:g} m2, C_fin_max {a['c_fin_max']:g}, "
          f"+/-{a['fin_max_deflection_deg']:g} deg, x = {a['x_fin_m']:g} m")
    print(f"  thrusters   {a['thruster_thrust_n']:g} N, |command| <= "
          f"{a['thruster_max_command']:g}, x = {a['x_thr_m']:g} m")
    print()
    print("aero tables")
    for key, t in s["aero_tables"].items():
        rng = ""
        if "alpha_deg_range" in t:
            rng = (f"alpha {t['alpha_deg_range'][0]:g}-{t['alpha_deg_range'][1]:g} deg, "
                   f"Mach {t['mach_range'][0]:g}-{t['mach_range'][1]:g}, "
                   f"{t['shape'][0]} x {t['shape'][1]} points")
        print(f"  {key:<13} {rng}  ({t.get('path', '')})")


def run(args) -> int:
    """Run the command; returns the exit code (0)."""
    from rlvstab.commands.outputs import check_output_flags
    from rlvstab.config.loader import load_vehicle
    from rlvstab.io_utils import write_json
    from rlvstab.studies.vehicle import summary

    if not (0.0 <= args.meco_fraction <= 1.0):
        raise ConfigError(f"value {args.meco_fraction!r} out of range; allowed: a fraction "
                          "in [0, 1]", source="--meco-fraction", value=args.meco_fraction)
    check_output_flags(args, "json")
    vehicle = load_vehicle(args.vehicle)
    s = summary(vehicle, args.meco_fraction)
    ascent = ascent_thrust()
    _print_summary(vehicle, s, ascent)
    if args.json:
        try:
            write_json(args.json, {"vehicle": vehicle.to_dict(), "summary": s,
                                   "ascent_thrust": ascent}, indent=2)
        except OSError as exc:
            raise ConfigError(f"cannot write {args.json!r}: {exc.strerror}", source="--json",
                              value=str(args.json)) from None
        print(f"\nwrote {args.json}")
    return 0
