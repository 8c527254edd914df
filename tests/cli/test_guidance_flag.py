"""``--guidance convex|ctv|ctv-drag`` on every command that flies or reads a trajectory.

Contract (issue 12, Build 4): the flag overrides the mission file's ``[recovery]`` law; it
is part of the mission's content, hence of every memo and disk-cache key; the law flown is
recorded in the JSON outputs and printed where the command names its trajectory; a bad
value is one argparse-like line naming the flag and the allowed values, exit code 2.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from rlvstab.cli import main
from rlvstab.missions import load_mission
from rlvstab.missions.laws import GUIDANCES, guidance_of

TESTS = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS / "fixtures"))  # mc_fake_physics, for in-process runs

from fixtures.mc_cli import FAKE  # noqa: E402

#: A private mission cache for this module (tests/cli/conftest.py).
pytestmark = pytest.mark.usefixtures("module_cache")

COMMANDS = ("simulate", "gains", "trim", "montecarlo", "report", "validate")


@pytest.mark.parametrize("command", COMMANDS)
def test_a_bad_guidance_is_one_line_exit_2(command, capsys, tmp_path):
    with pytest.raises(SystemExit) as exc:
        main([command, "--guidance", "pid"])
    err = capsys.readouterr().err
    assert exc.value.code == 2
    assert err.strip().count("\n") == 0
    assert "--guidance" in err and "'pid'" in err
    assert all(f"'{g}'" in err for g in GUIDANCES)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_offers_the_three_laws(command):
    from rlvstab.cli import build_parser
    sub = build_parser()._subparsers._group_actions[0].choices[command]
    action = next(a for a in sub._actions if "--guidance" in a.option_strings)
    assert tuple(action.choices) == GUIDANCES and action.default is None


def test_simulate_records_the_law_and_the_flag_is_part_of_the_cache_key(capsys, tmp_path):
    """``--guidance ctv`` flies the paper's Eqs. (47)-(49) at the ballistic pad: it misses
    (issue 12's table: 115 m/s at touchdown, 6.95 % of the propellant), while the file's
    law flown right after with the same cache lands: the two are not one cache entry."""
    default = guidance_of(load_mission("drl"))
    a, b = tmp_path / "ctv.json", tmp_path / "default.json"
    assert main(["simulate", "--guidance", "ctv", "--json", str(a)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "guidance ctv" in first
    assert main(["simulate", "--json", str(b)]) == 0
    assert f"guidance {default}" in capsys.readouterr().out.splitlines()[0]
    ctv, dflt = json.loads(a.read_text()), json.loads(b.read_text())
    assert ctv["guidance"] == "ctv" and dflt["guidance"] == default
    assert ctv["landed"] is False and ctv["recovery"]["touchdown_vz_mps"] > 50.0
    if default != "ctv":
        assert dflt["recovery"] != ctv["recovery"]


def test_gains_names_the_law_of_its_trajectory(capsys, tmp_path):
    out = tmp_path / "g.json"
    assert main(["gains", "--attitude", "perfect", "--guidance", "ctv", "--json",
                 str(out)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("trajectory:") and "ctv guidance" in first
    assert "ctv guidance" in json.loads(out.read_text())["trajectory"]


def test_montecarlo_passes_the_law_to_every_run_and_records_it(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main(["montecarlo", "--runs", "2", "--workers", "1", "--out", str(out), "--quiet",
                 "--no-figures", "--guidance", "ctv", *FAKE]) == 0
    assert "guidance ctv" in capsys.readouterr().out
    rec = json.loads((out / "runs.jsonl").read_text().splitlines()[0])
    assert rec["inputs"]["guidance"] == "ctv"
    assert json.loads((out / "summary.json").read_text())["guidance"] == "ctv"
    assert json.loads((out / "campaign.json").read_text())["definition"]["guidance"] == "ctv"


def test_a_campaign_without_the_law_keeps_its_definition_hash():
    """Campaigns stored before the key existed resume: the key is left out when unset."""
    from rlvstab.campaign import Campaign
    from rlvstab.campaign.definition import hash_definition
    c = Campaign(runs=3)
    d = c.to_dict()
    assert "guidance" not in d and c.definition_hash() == hash_definition(d)
    assert Campaign(runs=3, guidance="ctv").definition_hash() != c.definition_hash()
    assert Campaign.from_dict(Campaign(runs=3, guidance="convex").to_dict()).guidance == "convex"


def test_a_campaign_file_with_an_unknown_law_names_the_key(tmp_path):
    from rlvstab.campaign import load_campaign
    from rlvstab.errors import ConfigError
    p = tmp_path / "c.toml"
    p.write_text('[campaign]\nguidance = "pid"\n')
    with pytest.raises(ConfigError, match=r"campaign\.guidance.*allowed: convex, ctv, ctv-drag"):
        load_campaign(p)


def test_report_flies_every_mission_with_the_law(tmp_path):
    from rlvstab.commands.report import add_arguments, options_from_args
    from rlvstab.reporting import pipeline
    import argparse
    p = argparse.ArgumentParser()
    add_arguments(p)
    opts = options_from_args(p.parse_args(["--guidance", "ctv", "--out", str(tmp_path)]))
    assert opts.guidance == "ctv"
    ctx = pipeline.PipelineContext(opts)
    inputs = pipeline.stage_inputs(ctx)
    assert {guidance_of(m) for m in inputs.missions.values()} == {"ctv"}
    assert inputs.parameters["guidance"] == "ctv"


def test_validate_flies_its_blocks_with_the_law(tmp_path, capsys):
    out = tmp_path / "v.md"
    assert main(["validate", "--only", "table4", "--guidance", "ctv", "--out", str(out)]) == 0
    text = out.read_text()
    # the paper's CTV misses the ballistic DRL pad at ~115 m/s (issue 12), in the table
    rows = [[c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            for line in text.splitlines() if line.startswith("| DRL |")]
    vz = next(r for r in rows if r[1].startswith("touchdown") and "v_z" in r[1])
    assert float(vz[3]) > 50.0
