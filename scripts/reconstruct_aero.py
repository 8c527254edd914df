#!/usr/bin/env python
"""Reconstruct the aerodynamic tables of the full vehicle and of the first stage.

The paper's tables (AVIO's, Figs. 2-3) are not published; this script rebuilds tables of
C_D, C_L and x_CP over alpha_eff in [0, 180] deg and Mach with a public semi-empirical
method (see ``rlvstab/data/SOURCES_aero.md``):

* normal force after Jorgensen (NASA TR R-474, 1977)::

      C_N = (A_b/A_r) sin(2a) cos(a/2) + eta(M_n) c_dn(M_n) (A_p/A_r) sin^2(a),

  potential (slender-body) term acting at the slender-body centre of pressure of the
  leading end, viscous crossflow term at the planform centroid; for a > 90 deg the body is
  seen reversed (base leading) and the potential term uses a' = 180 deg - a and the area
  of the other end;
* crossflow drag c_dn(M_n = M |sin a|) after Gowen & Perkins (NACA TN 2960), finite-length
  factor eta after Jorgensen;
* axial force C_A = C_A0(M) cos^2 a (a <= 90 deg) and -C_A,180(M) cos^2 a (a > 90 deg):
  forward build-up (friction + nose wave drag + base drag) and Hoerner's blunt-face curve;
* C_L = C_N cos a - C_A sin a, C_D = C_N sin a + C_A cos a (inverse of the paper's Eq. 19);
* x_CP undefined at 0 and 180 deg: linearly extrapolated from the adjacent interval, as
  the paper does (Sec. II.C).

Inputs: ``rlvstab/data/aero/geometry.toml``.  Outputs: ``rlvstab/data/aero/full_vehicle.csv``,
``rlvstab/data/aero/first_stage.csv`` (columns alpha_deg, mach, cd, cl, xcp_m, long format,
sorted by alpha then Mach) and ``docs/figures/aero_tables.png``.  Deterministic: rerunning
writes byte-identical CSV files.

Usage::

    /work/venv/bin/python scripts/reconstruct_aero.py [--no-figure]
"""

from __future__ import annotations

import argparse
import math
import sys
try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
AERO_DIR = REPO / "rlvstab" / "data" / "aero"
GEOMETRY = AERO_DIR / "geometry.toml"
FIGURE = REPO / "docs" / "figures" / "aero_tables.png"

_trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2.0 has only trapz


# --------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Body:
    """Axisymmetric body for the method, stations from the first-stage base (x up).

    Attributes
    ----------
    name : str
        Configuration name.
    x_m, r_m : ndarray
        Dense profile r(x) from the nozzle exit to the top (nose tip or flat top).
    length_m : float
        Overall length including the nozzle, m (fineness ratio).
    planform_m2, x_planform_m : float
        Planform area and its centroid (viscous-crossflow centre of pressure).
    wetted_m2 : float
        Lateral wetted area of the body above the base (friction).
    x_pot_fwd_m, x_pot_rev_m : float
        Slender-body centre of pressure of the leading end, nose-first and base-first.
    trail_area_fwd, trail_area_rev : float
        Trailing-end area ratio A_b/A_r, nose-first (the base) and base-first (the top).
    blunt_nose : bool
        True when the nose-first leading end is a flat face (first stage).
    base_area_ratio : float
        Base-drag area / A_r (annulus while the engine burns).
    """

    name: str
    x_m: np.ndarray
    r_m: np.ndarray
    length_m: float
    planform_m2: float
    x_planform_m: float
    wetted_m2: float
    x_pot_fwd_m: float
    x_pot_rev_m: float
    trail_area_fwd: float
    trail_area_rev: float
    blunt_nose: bool
    base_area_ratio: float


def _ogive_radius(s, length, radius, shape):
    """Nose radius at distance ``s`` from the tip (tangent ogive or cone)."""
    if shape == "cone":
        return radius * s / length
    if shape != "tangent_ogive":
        raise SystemExit(f"geometry.toml: full_vehicle.nose_shape = {shape!r}; allowed: "
                         "'tangent_ogive' or 'cone'")
    rho = (radius ** 2 + length ** 2) / (2.0 * radius)
    return np.sqrt(np.maximum(rho ** 2 - (length - s) ** 2, 0.0)) + radius - rho


def _slender_body_cp(x, area, leading_at_top):
    """Centre of pressure of the potential normal force of the leading end.

    Slender-body theory: dN/dx is proportional to dS/dx, so the potential normal force of
    the leading end acts at the S-weighted mean station of the growth of the cross-section
    from the leading tip to the first station reaching the full area (jumps included: a
    flat leading face carries its whole force at the face).
    """
    a_ref = area.max()
    if leading_at_top:
        x, area = x[::-1], area[::-1]
    s_prev, moment, total = 0.0, 0.0, 0.0
    for xi, si in zip(x, area):
        ds = si - s_prev
        moment += xi * ds
        total += ds
        s_prev = si
        if si >= a_ref * (1.0 - 1e-12):
            break
    return moment / total


def build_body(name, geo, top_length_m, nose_length_m, nose_shape, burning):
    """Profile and integral properties of one configuration."""
    d = geo["reference"]["diameter_m"]
    r_body = d / 2.0
    a_ref = math.pi * r_body ** 2
    nz = geo["nozzle"]
    x_exit = -nz["protrusion_m"]
    n = 40001
    x = np.linspace(x_exit, top_length_m, n)
    r = np.full(n, r_body)
    in_nozzle = x < 0.0
    frac = (x[in_nozzle] - x_exit) / nz["protrusion_m"]
    d_exit, d_base = nz["exit_diameter_m"], nz["base_diameter_m"]
    r[in_nozzle] = 0.5 * (d_exit + frac * (d_base - d_exit))
    if nose_length_m > 0.0:
        x_sh = top_length_m - nose_length_m
        in_nose = x > x_sh
        r[in_nose] = _ogive_radius(top_length_m - x[in_nose], nose_length_m, r_body, nose_shape)
    area = math.pi * r ** 2
    planform = _trapz(2.0 * r, x)
    x_planform = _trapz(2.0 * r * x, x) / planform
    above = x >= 0.0
    drdx = np.gradient(r, x)
    wetted = _trapz((2.0 * math.pi * r * np.sqrt(1.0 + drdx ** 2))[above], x[above])
    x_pot_fwd = _slender_body_cp(x, area, leading_at_top=True)
    x_pot_rev = _slender_body_cp(x, area, leading_at_top=False)
    pot = geo["potential"]
    trail_rev = pot["full_vehicle_tip_area_ratio"] if nose_length_m > 0.0 else 1.0
    a_exit = math.pi * (nz["exit_diameter_m"] / 2.0) ** 2
    base_ratio = (a_ref - a_exit) / a_ref if burning else 1.0
    return Body(name=name, x_m=x, r_m=r, length_m=top_length_m - x_exit, planform_m2=planform,
                x_planform_m=x_planform, wetted_m2=wetted, x_pot_fwd_m=x_pot_fwd,
                x_pot_rev_m=x_pot_rev, trail_area_fwd=1.0, trail_area_rev=trail_rev,
                blunt_nose=nose_length_m <= 0.0, base_area_ratio=base_ratio)


# --------------------------------------------------------------------------------------
# Method
# --------------------------------------------------------------------------------------
def crossflow_eta(geo, fineness, mn):
    """Finite-length factor eta: Jorgensen's subsonic value, 1 for supersonic crossflow."""
    cf = geo["crossflow"]
    eta_sub = float(np.interp(fineness, cf["eta_fineness"], cf["eta_value"]))
    lo, hi = cf["eta_supersonic_from_mn"], cf["eta_supersonic_to_mn"]
    w = np.clip((mn - lo) / (hi - lo), 0.0, 1.0)
    return eta_sub + w * (1.0 - eta_sub)


def crossflow_cdn(geo, mn):
    """Crossflow drag coefficient c_dn(M_n) (Gowen & Perkins, full-scale subsonic)."""
    cf = geo["crossflow"]
    return np.interp(mn, cf["mn"], cf["cdn"])


def friction_ca(geo, body, mach):
    """Turbulent skin friction on the wetted area, per S_ref."""
    ax = geo["axial_forward"]
    re = ax["reynolds_per_m"] * body.length_m
    cf = 0.455 / math.log10(re) ** 2.58 / (1.0 + 0.144 * mach ** 2) ** 0.65
    a_ref = math.pi * (geo["reference"]["diameter_m"] / 2.0) ** 2
    return cf * body.wetted_m2 / a_ref


def base_drag(geo, mach):
    """Base-pressure drag per base area: 0.12 + 0.13 M^2 subsonic, 0.25/M supersonic."""
    ax = geo["axial_forward"]
    sub = ax["base_sub_a"] + ax["base_sub_b"] * mach ** 2
    sup = ax["base_sup"] / np.maximum(mach, 1.0)
    return np.where(mach < 1.0, sub, sup)


def nose_wave_drag(geo, mach):
    """Forebody (nose) pressure drag per S_ref of the full vehicle's ogive."""
    ax = geo["axial_forward"]
    fv = geo["full_vehicle"]
    d = geo["reference"]["diameter_m"]
    sigma_deg = math.degrees(math.atan(d / (2.0 * fv["nose_length_m"])))
    factor = ax["ogive_factor"] if fv["nose_shape"] == "tangent_ogive" else 1.0
    m0, m1 = ax["wave_onset_mach"], ax["wave_full_mach"]

    def supersonic(m):
        return factor * (0.083 + 0.096 / m ** 2) * (sigma_deg / 10.0) ** 1.69

    mach = np.asarray(mach, dtype=float)
    ramp = np.clip((mach - m0) / (m1 - m0), 0.0, 1.0) ** 2 * supersonic(m1)
    return np.where(mach >= m1, supersonic(np.maximum(mach, m1)), ramp)


def axial_forward(geo, body, mach):
    """Zero-lift axial force C_A0(M), nose first."""
    if body.blunt_nose:
        return axial_blunt(geo, body, mach)
    fv = geo["full_vehicle"]
    return (friction_ca(geo, body, mach) + nose_wave_drag(geo, mach)
            + body.base_area_ratio * base_drag(geo, mach) + fv["protuberance_ca"])


def axial_blunt(geo, body, mach):
    """Axial force with a flat face leading (Hoerner) plus the body's friction."""
    bl = geo["axial_blunt"]
    return np.interp(mach, bl["mach"], bl["ca"]) + friction_ca(geo, body, mach)


def normal_force(geo, body, alpha, mach):
    """C_N, potential and viscous parts and the centre of pressure at (alpha, M)."""
    a_ref = math.pi * (geo["reference"]["diameter_m"] / 2.0) ** 2
    fineness = body.length_m / geo["reference"]["diameter_m"]
    forward = alpha <= math.pi / 2.0
    a_lead = np.where(forward, alpha, math.pi - alpha)
    k_trail = np.where(forward, body.trail_area_fwd,
                       geo["potential"]["base_first_factor"] * body.trail_area_rev)
    pot = k_trail * np.sin(2.0 * a_lead) * np.cos(a_lead / 2.0)
    # Smooth the switch of leading end at 90 deg: the potential term of each branch has a
    # slope of -+sqrt(2) (A_b/A_r) per rad at 90 deg, which would put a kink (a spurious
    # local minimum of C_N) there; a fore-aft symmetric body must have dC_N/da = 0 at
    # 90 deg.  The term is faded out with a C1 smoothstep within +-fade of 90 deg.
    fade = math.radians(geo["potential"]["fade_half_width_deg"])
    t = np.clip(np.abs(alpha - math.pi / 2.0) / fade, 0.0, 1.0)
    pot = pot * t * t * (3.0 - 2.0 * t)
    mn = mach * np.abs(np.sin(alpha))
    visc = (crossflow_eta(geo, fineness, mn) * crossflow_cdn(geo, mn)
            * (body.planform_m2 / a_ref) * np.sin(alpha) ** 2)
    x_pot = np.where(forward, body.x_pot_fwd_m, body.x_pot_rev_m)
    cn = pot + visc
    with np.errstate(invalid="ignore", divide="ignore"):
        xcp = (pot * x_pot + visc * body.x_planform_m) / cn
    return cn, xcp


def build_table(geo, body, alpha_deg, mach):
    """Tables cd, cl, xcp (n_alpha x n_mach) of one configuration."""
    a = np.radians(alpha_deg)[:, None]
    m = np.asarray(mach, dtype=float)[None, :]
    cn, xcp = normal_force(geo, body, a, m)
    ca0 = axial_forward(geo, body, m)
    ca180 = axial_blunt(geo, body, m)
    ca = np.where(a <= math.pi / 2.0, ca0 * np.cos(a) ** 2, -ca180 * np.cos(a) ** 2)
    cd = cn * np.sin(a) + ca * np.cos(a)
    cl = cn * np.cos(a) - ca * np.sin(a)
    # Clean round-off at the exact end points (sin(pi) != 0 in floating point).
    cl[0, :] = 0.0
    cl[-1, :] = 0.0
    # x_CP undefined at 0 and 180 deg: linear extrapolation from the adjacent interval.
    xcp = xcp.copy()
    for i0, i1, i2 in ((0, 1, 2), (-1, -2, -3)):
        slope = (xcp[i2] - xcp[i1]) / (a[i2] - a[i1])
        xcp[i0] = xcp[i1] + slope * (a[i0] - a[i1])
    return cd, cl, xcp, cn, ca


def alpha_grid(geo):
    """Mirrored alpha grid, deg: fine near 0 and 180, regular in between."""
    g = geo["grid"]
    fine = [float(v) for v in g["alpha_fine_deg"]]
    step = float(g["alpha_step_deg"])
    mid = list(np.arange(fine[-1], 180.0 - fine[-1] + 1e-9, step))
    values = set(round(v, 9) for v in fine + mid + [180.0 - v for v in fine])
    return np.array(sorted(values))


def write_csv(path, alpha_deg, mach, cd, cl, xcp):
    """Long-format CSV, sorted by alpha then Mach, fixed formatting (deterministic)."""
    lines = ["alpha_deg,mach,cd,cl,xcp_m"]
    for i, a in enumerate(alpha_deg):
        for j, m in enumerate(mach):
            lines.append(f"{a:.4f},{m:.4f},{cd[i, j]:.6f},{cl[i, j]:.6f},{xcp[i, j]:.5f}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def plot(tables, path):
    """Figure like the paper's Figs. 2-3: C_D, C_L, x_CP vs alpha for a few Mach numbers."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    show_mach = [0.3, 0.8, 1.2, 2.0, 5.0]
    fig, axes = plt.subplots(2, 3, figsize=(14, 7.5), sharex=True)
    for row, (name, (alpha_deg, mach, cd, cl, xcp)) in enumerate(tables.items()):
        for m in show_mach:
            j = int(np.argmin(np.abs(np.asarray(mach) - m)))
            for col, data in enumerate((cd, cl, xcp)):
                axes[row, col].plot(alpha_deg, data[:, j], label=f"M = {mach[j]:g}")
        for col, lab in enumerate(("$C_D$", "$C_L$", "$x_{CP}$ from first-stage base (m)")):
            ax = axes[row, col]
            ax.set_ylabel(lab)
            ax.set_title(f"{name}: {lab}")
            ax.grid(True, alpha=0.3)
            ax.set_xticks(np.arange(0, 181, 30))
        axes[row, 0].legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel(r"$\alpha_{eff}$ (deg)")
    fig.suptitle("Reconstructed aerodynamic tables (Jorgensen NASA TR R-474, Gowen & Perkins, "
                 "Hoerner) - cf. paper Figs. 2-3")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def reconstruct(geo):
    """Both tables and the bodies: {name: (alpha_deg, mach, cd, cl, xcp)}, bodies."""
    fv, fs = geo["full_vehicle"], geo["first_stage"]
    bodies = {
        "full vehicle": build_body("full vehicle", geo, fv["length_m"], fv["nose_length_m"],
                                   fv["nose_shape"], fv["engine_burning"]),
        "first stage": build_body("first stage", geo, fs["length_m"], 0.0, "flat",
                                  fs["engine_burning"]),
    }
    alpha_deg = alpha_grid(geo)
    mach = np.array([float(v) for v in geo["grid"]["mach"]])
    tables = {}
    for name, body in bodies.items():
        cd, cl, xcp, _, _ = build_table(geo, body, alpha_deg, mach)
        tables[name] = (alpha_deg, mach, cd, cl, xcp)
    return tables, bodies


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-figure", action="store_true", help="skip the figure")
    args = parser.parse_args(argv)
    geo = tomllib.loads(GEOMETRY.read_text(encoding="utf-8"))
    tables, bodies = reconstruct(geo)
    for name, fname in (("full vehicle", "full_vehicle.csv"), ("first stage", "first_stage.csv")):
        write_csv(AERO_DIR / fname, *tables[name])
        b = bodies[name]
        print(f"{name}: L = {b.length_m:.2f} m (with nozzle), A_p = {b.planform_m2:.2f} m^2, "
              f"x_planform = {b.x_planform_m:.3f} m, S_wet = {b.wetted_m2:.1f} m^2, "
              f"x_pot nose-first = {b.x_pot_fwd_m:.3f} m, base-first = {b.x_pot_rev_m:.3f} m")
    if not args.no_figure:
        plot(tables, FIGURE)
        print(f"figure: {FIGURE.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
