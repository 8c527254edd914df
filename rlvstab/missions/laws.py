"""The recovery guidance law a mission flies, by name: read it, or choose another.

The law is the mission file's ``[recovery] guidance`` (:attr:`Recovery.guidance`);
``--guidance`` on the commands and the ``guidance`` key of a campaign override it through
:func:`with_guidance`, which returns a new :class:`~rlvstab.missions.config.MissionConfig`,
so the law is part of the mission's content and hence of every memo and disk-cache key
built from it.
"""

from __future__ import annotations

import dataclasses

from rlvstab.errors import ConfigError
from rlvstab.missions.config import GUIDANCE_LAWS

__all__ = ["GUIDANCES", "guidance_of", "with_guidance"]

#: Recovery guidance laws a mission can fly (:data:`rlvstab.missions.config.GUIDANCE_LAWS`).
GUIDANCES = GUIDANCE_LAWS


def guidance_of(mission) -> str:
    """The recovery guidance law a loaded mission flies (one of :data:`GUIDANCES`)."""
    return mission.recovery.guidance


def with_guidance(mission, guidance: str | None, flag: str = "--guidance"):
    """``mission`` flying the recovery law ``guidance`` (``None``: the mission's own).

    Raises
    ------
    ConfigError
        ``guidance`` is not one of :data:`GUIDANCES` (naming ``flag``).
    """
    if guidance is None or guidance == guidance_of(mission):
        return mission
    if guidance not in GUIDANCES:
        raise ConfigError(f"recovery guidance '{guidance}' is unknown; allowed: "
                          f"{', '.join(GUIDANCES)}", key=flag, value=guidance)
    return mission.replace(recovery=dataclasses.replace(mission.recovery, guidance=guidance))
