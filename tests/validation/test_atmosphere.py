"""US Standard Atmosphere 1976 against the published tables, and the extension above 81 km."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.environment.atmosphere import (AtmosphereTable, default_table, ussa1976)
from rlvstab.errors import ConfigError

# COESA, "U.S. Standard Atmosphere, 1976", NOAA-S/T 76-1562 / NASA-TM-X-74335 (1976):
# Table I (geometric-altitude pages: T, p, rho) and Table III (speed of sound).
# Columns: geometric altitude Z (m), T (K), p (Pa), rho (kg/m^3), a (m/s).
USSA1976_TABLE = [
    (0.0, 288.150, 1.01325e5, 1.2250e0, 340.29),
    (1000.0, 281.651, 8.9876e4, 1.1117e0, 336.43),
    (5000.0, 255.676, 5.4048e4, 7.3643e-1, 320.55),
    (11000.0, 216.774, 2.2699e4, 3.6480e-1, 295.15),
    (20000.0, 216.650, 5.5293e3, 8.8910e-2, 295.07),
    (32000.0, 228.490, 8.8906e2, 1.3555e-2, 303.02),
    (47000.0, 269.684, 1.1585e2, 1.4965e-3, 329.21),
    (51000.0, 270.650, 7.0458e1, 9.0690e-4, 329.80),
    (71000.0, 216.846, 4.4795e0, 7.1966e-5, 295.20),
]
# Same source at 86 km (top of the layer equations): p = 3.7338e-1 Pa, rho = 6.958e-6.
USSA1976_86KM = (86000.0, 3.7338e-1, 6.958e-6)


@pytest.mark.parametrize("z_m, t_k, p_pa, rho, a_mps", USSA1976_TABLE)
def test_matches_published_1976_table(z_m, t_k, p_pa, rho, a_mps):
    # the table prints 5 significant figures for p, rho, a and 0.001 K for T;
    # 1e-4 relative is one unit in the 4th-5th figure
    atm = ussa1976(z_m)
    assert float(atm.temperature) == pytest.approx(t_k, abs=2e-3)
    assert float(atm.pressure) == pytest.approx(p_pa, rel=1e-4)
    assert float(atm.density) == pytest.approx(rho, rel=1e-4)
    assert float(atm.speed_of_sound) == pytest.approx(a_mps, rel=1e-4)


def test_layer_equations_reach_published_86km_state():
    z, p, rho = USSA1976_86KM
    atm = ussa1976(z)
    assert float(atm.pressure) == pytest.approx(p, rel=2e-4)
    assert float(atm.density) == pytest.approx(rho, rel=2e-4)


def test_vectorised_shape_and_scalar_agree():
    z = np.array([[0.0, 11000.0], [47000.0, 95000.0]])
    atm = ussa1976(z)
    for name in ("density", "pressure", "temperature", "speed_of_sound"):
        arr = getattr(atm, name)
        assert arr.shape == z.shape
        assert float(arr[1, 1]) == pytest.approx(float(getattr(ussa1976(95000.0), name)),
                                                 rel=1e-14)
    assert ussa1976(5000.0).density.shape == ()


def test_ideal_gas_and_sound_speed_consistent():
    z = np.linspace(-5000.0, 150000.0, 301)
    atm = ussa1976(z)
    r_air = 287.05287
    np.testing.assert_allclose(atm.pressure, atm.density * r_air * atm.temperature, rtol=1e-12)
    np.testing.assert_allclose(atm.speed_of_sound, np.sqrt(1.4 * r_air * atm.temperature),
                               rtol=1e-12)


def test_continuous_at_81km():
    below, above = ussa1976(np.array([81000.0 - 1e-3, 81000.0 + 1e-3])).density
    assert above == pytest.approx(below, rel=1e-6)
    t_below, t_above = ussa1976(np.array([80999.999, 81000.001])).temperature
    assert t_above == pytest.approx(t_below, abs=1e-5)


def test_density_positive_monotone_above_81km_and_hydrostatic():
    z = np.linspace(80000.0, 200000.0, 12001)
    atm = ussa1976(z)
    assert np.all(atm.density > 0.0)
    assert np.all(np.diff(atm.density) < 0.0)
    # hydrostatic balance dp/dz = -rho g(z) (checked by finite differences)
    g = 9.80665 * (6356766.0 / (6356766.0 + z)) ** 2
    dpdz = np.gradient(atm.pressure, z)
    np.testing.assert_allclose(dpdz[1:-1], -(atm.density * g)[1:-1], rtol=2e-3)
    # speed of sound held above 86 km (isothermal extension)
    a = atm.speed_of_sound[z >= 86000.0]
    assert np.ptp(a) < 1e-9


def test_isothermal_extension_close_to_1976_at_90km():
    # 1976 Table I, Z = 90 km: rho = 3.416e-6 kg/m^3 (kinetic T ~ 186.87 K there)
    assert float(ussa1976(90000.0).density) == pytest.approx(3.416e-6, rel=2e-3)


def test_below_minus_5km_clamped_and_non_finite_rejected():
    assert float(ussa1976(-8000.0).density) == float(ussa1976(-5000.0).density)
    with pytest.raises(ConfigError, match="finite"):
        ussa1976(float("nan"))
    with pytest.raises(ConfigError):
        ussa1976(np.array([0.0, np.inf]))


def test_table_agrees_with_model():
    table = default_table()
    z = np.linspace(-5000.0, 160000.0, 33001) + 3.7  # off-grid points
    exact = ussa1976(z)
    vec = table.properties(z)
    np.testing.assert_allclose(vec.density, exact.density, rtol=1e-4)
    np.testing.assert_allclose(vec.pressure, exact.pressure, rtol=1e-4)
    np.testing.assert_allclose(vec.speed_of_sound, exact.speed_of_sound, rtol=1e-4)
    np.testing.assert_allclose(vec.temperature, exact.temperature, rtol=1e-4)
    for zi, rho, a in zip(z[::97], exact.density[::97], exact.speed_of_sound[::97]):
        r_t, a_t = table.density_sound(float(zi))
        assert type(r_t) is float and type(a_t) is float
        assert r_t == pytest.approx(rho, rel=1e-4)
        assert a_t == pytest.approx(a, rel=1e-4)
        r2, a2, p2 = table.density_sound_pressure(float(zi))
        assert (r2, a2) == (r_t, a_t)


def test_table_is_cached_and_validated():
    assert default_table() is default_table()
    with pytest.raises(ConfigError):
        AtmosphereTable(step_m=0.0)
    with pytest.raises(ConfigError):
        AtmosphereTable(z_max_m=50000.0)
    rho_nan, a_nan = default_table().density_sound(float("nan"))
    assert math.isnan(rho_nan) and math.isnan(a_nan)
    assert default_table().density_sound(float("inf"))[0] == 0.0
