"""Seeding of a campaign: the inputs of run ``k`` depend only on ``(campaign, k)``.

Run ``k`` draws its wind seed (``integers(0, 2**32)``, the first draw) from
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(k,)))``, which is the ``k``-th
child of ``SeedSequence(seed).spawn(runs)``; each active dispersion draws from that
child's own child ``1 + j`` (``spawn_key=(k, 1 + j)``, ``j`` the dispersion's fixed index
in :data:`~rlvstab.campaign.definition.KNOWN_DISPERSIONS`), so switching one dispersion on
or reordering the file changes no other value.  A run therefore depends only on
``(campaign, k)``, never on the number of workers, the order of completion or an
interruption.
"""

from __future__ import annotations

import numpy as np

from rlvstab.campaign.definition import KNOWN_DISPERSIONS, Campaign

__all__ = ["run_seed_sequence", "dispersion_seed_sequence", "run_inputs"]

_WIND_SEED_HIGH = 2 ** 32


def run_seed_sequence(seed: int, k: int) -> np.random.SeedSequence:
    """Seed sequence of run ``k``: ``SeedSequence(seed, spawn_key=(k,))``.

    Identical to ``SeedSequence(seed).spawn(runs)[k]`` for any ``runs > k``, without
    spawning the ``k`` preceding children.
    """
    return np.random.SeedSequence(seed, spawn_key=(int(k),))


def dispersion_seed_sequence(seed: int, k: int, name: str) -> np.random.SeedSequence:
    """Seed sequence of dispersion ``name`` in run ``k``.

    ``SeedSequence(seed, spawn_key=(k, 1 + j))`` with ``j`` the fixed index of ``name`` in
    :data:`KNOWN_DISPERSIONS` (new names are appended there, never inserted), i.e. child
    ``1 + j`` of run ``k``'s sequence.  A dispersed value therefore depends only on the
    master seed, the run, the name and its own (nominal, sigma, distribution): not on the
    order of the campaign file nor on which other dispersions are on.
    """
    j = list(KNOWN_DISPERSIONS).index(name)
    return np.random.SeedSequence(seed, spawn_key=(int(k), 1 + j))


def run_inputs(campaign: Campaign, k: int) -> dict:
    """Inputs of run ``k`` (the ``inputs`` of ``run_one``), all sampled values included."""
    if not 0 <= k < campaign.runs:
        raise ValueError(f"run index {k} outside 0..{campaign.runs - 1}")
    rng = np.random.default_rng(run_seed_sequence(campaign.seed, k))
    wind_seed = int(rng.integers(0, _WIND_SEED_HIGH))
    dispersions = {}
    for d in sorted((d for d in campaign.dispersions if d.active), key=lambda d: d.name):
        dispersions[d.name] = d.sample(np.random.default_rng(
            dispersion_seed_sequence(campaign.seed, k, d.name)))
    out = {"run": int(k), "mission": campaign.mission, "attitude": campaign.attitude,
           "wind": campaign.wind, "wind_seed": wind_seed, "dispersions": dispersions,
           "vehicle_path": campaign.vehicle_path}
    if campaign.guidance is not None:  # absent: the mission file's law
        out["guidance"] = campaign.guidance
    return out


