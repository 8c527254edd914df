"""``rlvstab validate``: regenerate the tables of docs/validation.md from simulations."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from rlvstab.cli import add_vehicle_argument
from rlvstab.commands.common import add_guidance_argument

NAME = "validate"
HELP = "regenerate the validation tables (rlvstab beside the paper) in docs/validation.md"


def add_arguments(p):
    """Options of ``rlvstab validate``."""
    p.add_argument("--out", default="docs/validation.md",
                   help="Markdown file whose generated blocks are rewritten "
                        "(default: docs/validation.md)")
    p.add_argument("--only", nargs="*", metavar="BLOCK",
                   help="regenerate only these blocks (default: all)")
    add_guidance_argument(p)
    add_vehicle_argument(p)


def run(args) -> int:
    """Entry point."""
    from rlvstab.commands.outputs import check_output_path
    from rlvstab.config.loader import load_vehicle
    from rlvstab.errors import ConfigError
    from rlvstab.io_utils import atomic_write_text
    from rlvstab.validation import BLOCKS, merge_blocks, render_markdown, run_blocks
    if args.only:
        bad = [b for b in args.only if b not in BLOCKS]
        if bad:
            raise ConfigError(f"unknown block(s) {', '.join(bad)}; allowed: "
                              f"{', '.join(BLOCKS)}", key="--only")
    check_output_path(args.out, "--out")
    vehicle = load_vehicle(args.vehicle)
    t0 = time.perf_counter()

    def progress(name):
        print(f"validate: {name} ... ({time.perf_counter() - t0:.1f} s)", file=sys.stderr)

    import os
    if args.guidance:
        print(f"validate: recovery guidance {args.guidance} (overrides the mission files'; "
              "the guidance-comparison blocks fly every law)", file=sys.stderr)
    blocks = run_blocks(args.only, vehicle, progress, workers=os.cpu_count() or 1,
                        guidance=args.guidance)
    rendered = {}
    failed = 0
    for name, b in blocks.items():
        if isinstance(b, Exception):
            failed += 1
            print(f"validate: block '{name}' failed: {b}", file=sys.stderr)
            continue
        rendered[name] = render_markdown(b)
    out = Path(args.out)
    for b in blocks.values():
        if not isinstance(b, Exception) and b.data.get("histories"):
            from rlvstab.reporting.figures.guidance import save_guidance_figures
            for p in save_guidance_figures(b.data["histories"], out.parent / "figures"):
                print(f"validate: wrote {p}", file=sys.stderr)
    text = out.read_text(encoding="utf-8") if out.exists() else "# rlvstab validation\n"
    atomic_write_text(out, merge_blocks(text, rendered))
    print(f"validate: wrote {out} ({len(rendered)} blocks, {failed} failed) in "
          f"{time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 1 if failed else 0
