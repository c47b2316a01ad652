"""Schedules built from the EVA study config: balance, determinism, files, CLI."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from evakit.cli import cli
from evakit.design.balance import (
    carryover_counts,
    condition_position_counts,
    off_diagonal_spread,
    scenario_block_counts,
    spread,
)
from evakit.design.schedule import build_schedule, write_schedule


def test_schedule_layout(eva_study):
    sched = build_schedule(eva_study)
    t = sched.trials
    assert list(t.columns) == ["participant", "position", "block", "scenario", "trial",
                               "condition"]
    assert len(t) == 30 * 4 * 3
    for _, g in t.groupby("participant"):
        assert list(g["position"]) == list(range(1, 13))
        assert sorted(set(g["scenario"])) == sorted(eva_study.scenario_ids)
        # each scenario once as a block, each condition once within it
        assert g.groupby("scenario")["condition"].apply(sorted).map(tuple).nunique() == 1
        assert set(g.groupby("block")["scenario"].nunique()) == {1}
    ident = sched.identification
    assert list(ident.columns) == ["participant", "position", "agent", "emotion", "gender"]
    per = ident[ident.participant == "P01"]
    assert len(per) == 8
    assert per.groupby("emotion")["gender"].apply(sorted).map(tuple).unique().tolist() == [
        ("female", "male")]


@pytest.mark.parametrize("n, cond_spread, scen_spread", [(6, 0, 1), (12, 0, 0), (30, 0, 1),
                                                         (31, 1, 1)])
def test_balance_properties(eva_study, n, cond_spread, scen_spread):
    sched = build_schedule(eva_study, participants=n)
    t = sched.trials
    pos = condition_position_counts(t, eva_study.condition_ids)
    for scen in eva_study.scenario_ids:
        assert spread(pos.loc[scen]) == cond_spread
    assert spread(scenario_block_counts(t, eva_study.scenario_ids)) == scen_spread
    cond_carry = carryover_counts(t, factor="condition", order=eva_study.condition_ids)
    scen_carry = carryover_counts(t, factor="scenario", order=eva_study.scenario_ids)
    if n % 6 == 0:  # whole Williams cycles of the 6 condition sequences: carryover exact
        assert off_diagonal_spread(cond_carry) == 0
    if n % 4 == 0:
        assert off_diagonal_spread(scen_carry) == 0
    else:
        assert off_diagonal_spread(scen_carry) <= 2
    balanced = n % 12 == 0
    assert (len(sched.notes) == 0) == balanced
    if not balanced:
        assert any("not a multiple" in note for note in sched.notes)
    assert sched.cycle == 12


def test_same_seed_same_bytes_other_seed_other_assignment(eva_study, tmp_path):
    a = write_schedule(build_schedule(eva_study, seed=5), tmp_path / "a", eva_study)
    b = write_schedule(build_schedule(eva_study, seed=5), tmp_path / "b", eva_study)
    c = write_schedule(build_schedule(eva_study, seed=6), tmp_path / "c", eva_study)
    for key in ("schedule", "identification", "balance"):
        assert a[key].read_bytes() == b[key].read_bytes()
    assert a["schedule"].read_bytes() != c["schedule"].read_bytes()


def test_balance_md_reports_imbalance(eva_study, tmp_path):
    paths = write_schedule(build_schedule(eva_study, participants=31), tmp_path, eva_study)
    text = paths["balance"].read_text()
    assert "31 participants is not a multiple of the 6 condition sequences" in text
    assert "## Condition carryover" in text and "## Scenarios at each block position" in text


def test_random_and_fixed_designs(eva_study):
    from evakit.config.schema import Counterbalancing

    study = eva_study.model_copy(update={"counterbalancing": Counterbalancing(
        scenarios="fixed", conditions="random")})
    sched = build_schedule(study, participants=10)
    first_blocks = sched.trials[sched.trials.trial == 1].groupby("participant")["scenario"]
    assert all(list(v) == list(study.scenario_ids) for _, v in first_blocks)
    assert any("random" in n for n in sched.notes)


def test_schedule_cli(eva_config_path, tmp_path):
    result = CliRunner().invoke(cli, ["schedule", str(eva_config_path), "-e", str(tmp_path),
                                      "--participants", "12", "--seed", "3"])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "schedule.csv").is_file() and (tmp_path / "balance.md").is_file()
    assert "12 participants" in result.output


def test_schedule_cli_bad_participants(eva_config_path, tmp_path):
    result = CliRunner().invoke(cli, ["schedule", str(eva_config_path), "-e", str(tmp_path),
                                      "--participants", "0"])
    assert result.exit_code == 2


def test_schedule_cli_records_database_and_refuses_a_different_one(eva_config_path, tmp_path):
    runner = CliRunner()
    args = ["schedule", str(eva_config_path), "-e", str(tmp_path), "--participants", "6"]
    first = runner.invoke(cli, [*args, "--seed", "1"])
    assert first.exit_code == 0, first.output
    assert (tmp_path / "study.sqlite").is_file()
    before = (tmp_path / "schedule.csv").read_bytes()
    again = runner.invoke(cli, [*args, "--seed", "1"])
    assert again.exit_code == 0 and "already recorded" in again.output
    other = runner.invoke(cli, [*args, "--seed", "2"])
    assert other.exit_code != 0
    assert "Traceback" not in other.output
    assert (tmp_path / "schedule.csv").read_bytes() == before  # nothing half-written
    replaced = runner.invoke(cli, [*args, "--seed", "2", "--replace"])
    assert replaced.exit_code == 0, replaced.output
    assert (tmp_path / "schedule.csv").read_bytes() != before


def test_negative_seed_is_bad_input(tmp_path, eva_study, eva_config_path):
    # a negative seed used to end in numpy's SeedSequence traceback (exit 1)
    from evakit.errors import ScheduleError

    with pytest.raises(ScheduleError, match="seed must be a non-negative integer, got -1"):
        build_schedule(eva_study, participants=4, seed=-1)
    result = CliRunner().invoke(
        cli, ["schedule", str(eva_config_path), "-e", str(tmp_path), "--seed", "-1"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "'--seed': -1 is not in the range x>=0" in result.output
