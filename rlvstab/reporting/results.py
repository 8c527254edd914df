"""What the report is built from: typed results of the analyses, one field per analysis.

Each field holds the analysis' own result object, a
:class:`~rlvstab.reporting.model.Failure` (the stage raised; the section is shown as
failed) or None (the analysis was not run; the section is left out).  The stages of
:mod:`rlvstab.reporting.pipeline` fill a :class:`ReportResults`; the section builders of
:mod:`rlvstab.reporting.sections` read it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = ["ReportInputs", "WindSweep", "ValidationTables", "ReportResults"]


@dataclass(frozen=True)
class ReportInputs:
    """The inputs of a report run.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle flown (``rlvstab.config.schema.Vehicle``).
    missions : dict of str to MissionConfig
        The mission files of the missions in the report (``"drl"``, ``"rtls"``): their
        ``[landing]`` criteria judge the touchdowns.
    parameters : dict
        Analysis parameters of this report (``mission``, ``wn_radps``, ``zeta``, ...).
    data_sources : tuple of (str, str)
        (data, where it comes from).
    software : dict
        Package -> installed version.
    seeds : dict
        Seeds of the random analyses (empty: deterministic analyses only).
    input_hash : str
        SHA-256 of the vehicle data and the parameters.
    command : str
        The command line.
    """

    vehicle: Any
    missions: dict
    parameters: dict
    data_sources: tuple = ()
    software: dict = field(default_factory=dict)
    seeds: dict = field(default_factory=dict)
    input_hash: str = ""
    command: str = ""


@dataclass(frozen=True)
class WindSweep:
    """The Q-alpha wind sweep (Fig. 14) and the flight phases of its trajectory.

    Parameters
    ----------
    sweep : QAlphaSweep
        :func:`rlvstab.analysis.trim.q_alpha_wind_sweep` result (histories and peaks).
    phases : tuple of (str, float, float)
        Flight phases of the trajectory the sweep was computed on.
    """

    sweep: Any
    phases: tuple = ()


@dataclass(frozen=True)
class ValidationTables:
    """The generated tables of ``docs/validation.md`` recomputed for the report.

    Parameters
    ----------
    blocks : dict of str to Block or Exception
        :func:`rlvstab.validation.run_blocks` output (an exception: that block failed).
    skipped : tuple of str
        Blocks not recomputed (too long for a report).
    elsewhere : dict of str to str
        Blocks not repeated because a section shows them (block -> section title).
    """

    blocks: dict
    skipped: tuple = ()
    elsewhere: dict = field(default_factory=dict)


@dataclass
class ReportResults:
    """Everything a report shows; see the module docstring for None and Failure.

    Parameters
    ----------
    inputs : ReportInputs
    missions : dict of str to MissionResult
        Perfect-attitude missions, ``"drl"`` and ``"rtls"``.
    closed_loop : MissionResult
        The closed-loop flight of the report's mission.
    closed_loop_mission : str
        Name of that mission (the key of its criteria in ``inputs.missions``).
    gains : GainsAnalysis
        Gain schedule, effectiveness, margins along the flight (Fig. 8).
    wind_sweep : WindSweep
    trim : TrimStudy
        :func:`rlvstab.studies.trim.trim_study` result (labelled TrimAnalysis cases).
    montecarlo : dict
        The campaign's ``{"summary": <summary.json>, "runs": [records]}``.
    validation : ValidationTables
    """

    inputs: Any = None
    missions: dict = field(default_factory=dict)
    closed_loop: Any = None
    closed_loop_mission: str = "drl"
    gains: Any = None
    wind_sweep: Any = None
    trim: Any = None
    montecarlo: Any = None
    validation: Any = None

    def mission_config(self, name: str):
        """The MissionConfig of mission ``name`` (None when the inputs are not there)."""
        inputs = self.inputs
        if not isinstance(inputs, ReportInputs):
            return None
        return inputs.missions.get(name)
