"""Section builders: the typed results of the analyses -> report Sections.

One module per section; each builder takes the result object of its analysis (see
:class:`~rlvstab.reporting.results.ReportResults` for which) and returns a
:class:`~rlvstab.reporting.model.Section`, or ``None`` when the analysis is absent.  A
result that is a :class:`~rlvstab.reporting.model.Failure` gives a section with status
'failed' and the error in a marked box.  A builder that meets malformed data raises;
:func:`build_report` turns that into a failed section too, so one bad result never stops
the report.  The numbers of the paper come from :mod:`rlvstab.validation.paper`; the
landing criteria from each mission's file (``MissionConfig.landing_*``).

Adding a section: write ``my_section(result) -> Section | None`` in a new module here (use
:func:`~rlvstab.reporting.sections.common.start` for the absent/failed logic and
:func:`~rlvstab.reporting.sections.common.add_figure` for figures), append
``("my_key", "My title", lambda results: my_section(results.my_field))`` to
:data:`SECTION_BUILDERS` and give the pipeline a stage filling ``results.my_field``.
"""

from __future__ import annotations

from rlvstab.reporting.model import Failure, Report, Section
from rlvstab.reporting.sections.closed_loop import closed_loop_section
from rlvstab.reporting.sections.common import is_failure
from rlvstab.reporting.sections.configuration import configuration_section, software_versions
from rlvstab.reporting.sections.guidance_comparison import guidance_comparison_section
from rlvstab.reporting.sections.montecarlo import montecarlo_section
from rlvstab.reporting.sections.stability import stability_section
from rlvstab.reporting.sections.summary import summary_section
from rlvstab.reporting.sections.table4 import table4_section
from rlvstab.reporting.sections.trajectories import trajectories_section
from rlvstab.reporting.sections.trim import trim_section
from rlvstab.reporting.sections.validation import validation_section
from rlvstab.reporting.sections.wind_sweep import wind_sweep_section

__all__ = ["SECTION_BUILDERS", "SECTIONS_WITHOUT_VALIDATION", "build_report", "build_sections",
           "is_failure", "software_versions",
           "summary_section", "configuration_section", "trajectories_section",
           "table4_section", "stability_section", "closed_loop_section", "wind_sweep_section",
           "trim_section", "montecarlo_section", "validation_section",
           "guidance_comparison_section"]


def _closed_loop(results):
    return closed_loop_section(results.closed_loop,
                               results.mission_config(results.closed_loop_mission),
                               getattr(results.inputs, "vehicle", None))


#: (section key, section title, builder of ReportResults) in report order, after the
#: summary.
SECTION_BUILDERS = [
    ("configuration", "Configuration", lambda r: configuration_section(r.inputs)),
    ("trajectories", "Trajectories", lambda r: trajectories_section(r.missions or None)),
    ("table4", "Table 4 comparison", lambda r: table4_section(r.missions or None)),
    ("stability", "Stability and control", lambda r: stability_section(r.gains)),
    ("closed_loop", "Closed-loop DRL", _closed_loop),
    ("wind_sweep", "Q-alpha wind sweep", lambda r: wind_sweep_section(r.wind_sweep)),
    ("trim", "Trim", lambda r: trim_section(r.trim)),
    ("montecarlo", "Monte-Carlo", lambda r: montecarlo_section(r.montecarlo)),
    ("guidance_comparison", "Guidance comparison",
     lambda r: guidance_comparison_section(r.validation)),
    ("validation", "Validation appendix", lambda r: validation_section(r.validation)),
]


#: Sections that do not show the validation tables (built before they are ready).
SECTIONS_WITHOUT_VALIDATION = tuple(k for k, _, _ in SECTION_BUILDERS
                                    if k not in ("guidance_comparison", "validation"))


def build_sections(results, keys=None) -> dict:
    """``{key: Section or None}`` of the builders of :data:`SECTION_BUILDERS` named in
    ``keys`` (default: all); a builder that raises gives a failed section."""
    out = {}
    for key, title_, builder in SECTION_BUILDERS:
        if keys is not None and key not in keys:
            continue
        try:
            out[key] = builder(results)
        except Exception as exc:  # noqa: BLE001 - a bad result must not stop the report
            out[key] = _builder_error(key, title_, exc)
    return out


def _builder_error(key: str, title: str, exc: Exception) -> Section:
    return Section(key, title, "failed",
                   error="report builder error: " + Failure.from_exception(exc).error)


def build_report(results, title: str = "Stability report", subtitle: str = "",
                 metadata=None, prebuilt=None) -> Report:
    """Assemble the report: summary first, then every section whose result is present.

    Parameters
    ----------
    results : ReportResults
        The analyses' results (None: absent, Failure: failed).
    title, subtitle : str
        Title page.
    metadata : mapping, optional
        Title-page key/value lines.
    prebuilt : mapping, optional
        ``{key: Section or None}`` already built from these results
        (:func:`build_sections`), used instead of building them again.

    Returns
    -------
    Report
        A builder that raises on malformed data gives a failed section
        ("report builder error: ...") instead of stopping the report.
    """
    prebuilt = dict(prebuilt or {})
    todo = [k for k, _, _ in SECTION_BUILDERS if k not in prebuilt]
    built = {**prebuilt, **build_sections(results, todo)}
    sections = [built[k] for k, _, _ in SECTION_BUILDERS if built.get(k) is not None]
    try:
        summary = summary_section(results, sections)
    except Exception as exc:  # noqa: BLE001
        summary = _builder_error("summary", "Summary", exc)
    return Report(title, subtitle, dict(metadata or {}), [summary] + sections)
