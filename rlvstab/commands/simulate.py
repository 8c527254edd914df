"""``rlvstab simulate``: fly DRL or RTLS and print the Table 4 indicators."""

from __future__ import annotations

import sys

from rlvstab.cli import add_vehicle_argument
from rlvstab.commands.common import add_guidance_argument

NAME = "simulate"
HELP = "fly a launch-and-recovery mission (DRL or RTLS) and print its Table 4 indicators"
DESCRIPTION = ("Fly the nonlinear launch-and-recovery trajectory of the booster with "
               "perfect or closed-loop attitude control, print the Table 4 indicators beside "
               "the paper's values, and optionally write them as JSON and the time "
               "histories as CSV.")


def add_arguments(p):
    """Options of ``rlvstab simulate``."""
    p.add_argument("--mission", default="drl",
                   help="drl, rtls or a mission TOML file (default: drl)")
    p.add_argument("--attitude", default="perfect", choices=("perfect", "closed-loop"),
                   help="attitude mode (default: perfect)")
    p.add_argument("--wind", default="none", choices=("none", "light", "moderate", "severe"),
                   help="Dryden gust level on ascent and descent (default: none)")
    p.add_argument("--seed", type=int, default=None, help="seed of the gust generator")
    add_guidance_argument(p)
    add_vehicle_argument(p)
    p.add_argument("--json", metavar="PATH", help="write the indicators as JSON")
    p.add_argument("--csv", metavar="PATH", help="write the time histories as CSV")


def gust_seed(args) -> int | None:
    """The seed of the gust generator the flags give (``None`` without wind).

    ``--seed`` with ``--wind none`` draws nothing: it is dropped with a one-line warning
    on stderr (the flight and its output are those without ``--seed``).  With wind and
    no ``--seed``, the perfect-attitude flight uses seed 0.

    Raises
    ------
    ConfigError
        ``--seed`` is negative.
    """
    from rlvstab.errors import ConfigError
    seed = args.seed
    if seed is not None and seed < 0:
        raise ConfigError(f"must be an integer >= 0, got {seed}", source="--seed", value=seed)
    if args.wind == "none":
        if seed is not None:
            print(f"rlvstab {NAME}: warning: --seed {seed} is unused with --wind none (no "
                  "gusts to draw)", file=sys.stderr)
        return None
    if args.attitude == "perfect" and seed is None:
        return 0
    return seed


def run_simulation(args):
    """Run the simulation the arguments describe; returns ``(MissionConfig, MissionResult)``.

    The flight is read from the disk cache (:class:`rlvstab.cache.DiskCache` at
    ``$RLVSTAB_CACHE``, keyed on the vehicle, the mission with its recovery guidance
    (``--guidance`` overrides the file's), the attitude mode, the wind, the seed and the
    code fingerprint) when an identical command ran before, and stored
    there otherwise; ``RLVSTAB_CACHE=off`` flies every time.
    """
    from rlvstab.cache import DiskCache
    from rlvstab.config.loader import load_vehicle
    from rlvstab.studies.flights import fly, resolve_inputs, with_guidance
    seed = gust_seed(args)
    vehicle, mission = resolve_inputs(load_vehicle(args.vehicle), args.mission)
    mission = with_guidance(mission, args.guidance)
    return mission, fly(vehicle, mission, attitude=args.attitude, wind=args.wind, seed=seed,
                        disk=DiskCache.from_env())


def run(args) -> int:
    """Entry point: output paths are checked first, then the mission is flown."""
    from rlvstab.commands.outputs import check_output_flags
    from rlvstab.io_utils import write_json
    from rlvstab.studies.flights import guidance_of
    from rlvstab.validation.summary import summary_table
    check_output_flags(args, "json", "csv")
    mission, result = run_simulation(args)
    for note in mission.notes:
        print(f"rlvstab {NAME}: note: {note}", file=sys.stderr)
    print(summary_table(result, mission))
    if args.json:
        # exactly the documented shape (issue 4); the closed loop's extra "control"
        # numbers are in the report and docs/validation.md
        keys = ("mission", "attitude", "wind", "seed", "landed", "launch", "recovery",
                "events")
        doc = {k: result.indicators[k] for k in keys}
        doc["guidance"] = guidance_of(mission)
        write_json(args.json, doc)
        print(f"wrote {args.json}", file=sys.stderr)
    if args.csv:
        result.trajectory.to_csv(args.csv)
        print(f"wrote {args.csv}", file=sys.stderr)
    return 0
