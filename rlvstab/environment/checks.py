"""Argument checks shared by the environment models (one message form, ConfigError)."""

from __future__ import annotations

import math

from rlvstab.errors import ConfigError

__all__ = ["finite_float", "positive_float"]


def finite_float(value, key: str) -> float:
    """``float(value)``, or ConfigError naming ``key`` if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConfigError("must be a finite number", key=key, value=value) from None
    if not math.isfinite(x):
        raise ConfigError("must be a finite number", key=key, value=value)
    return x


def positive_float(value, key: str) -> float:
    """``float(value)`` > 0, or ConfigError naming ``key``."""
    x = finite_float(value, key)
    if x <= 0.0:
        raise ConfigError("must be a positive finite number", key=key, value=value)
    return x
