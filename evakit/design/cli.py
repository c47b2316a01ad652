"""``evakit schedule``."""

from __future__ import annotations

import click

from evakit.errors import ScheduleError
from evakit.store.cliutil import os_errors_as


@click.command("schedule")
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("-e", "--experiment-dir", type=click.Path(file_okay=False), default=None,
              help="Experiment directory (default: experiments/<study name>/).")
@click.option("--participants", type=click.IntRange(min=1), default=None,
              help="Number of participants (default: the config's participants.count).")
@click.option("--seed", type=click.IntRange(min=0), default=None,
              help="Seed of the assignment (default: config).")
@click.option("--replace", is_flag=True,
              help="Replace a different schedule already recorded in study.sqlite.")
@os_errors_as(ScheduleError)
def schedule_command(config: str, experiment_dir: str | None, participants: int | None,
                     seed: int | None, replace: bool) -> None:
    """Write counterbalanced schedules for a study.

    Writes schedule.csv (participant, position, block, scenario, trial, condition),
    identification.csv (participant, position, agent, emotion, gender) and balance.md into
    the experiment directory, and records participants and schedule in study.sqlite.

    \b
    Example:
      evakit schedule configs/eva2019.yaml --participants 24 --seed 7
    """
    from evakit.config import load_study
    from evakit.design.schedule import build_schedule, write_schedule
    from evakit.paths import experiment_dir as default_dir
    from evakit.store.database import database_path, record_schedule

    study = load_study(config)
    schedule = build_schedule(study, participants=participants, seed=seed)
    out = default_dir(study.name, experiment_dir)
    out.mkdir(parents=True, exist_ok=True)
    # The database first: if it refuses (another schedule with answers), no file changes.
    record = record_schedule(database_path(study, out), study, schedule, replace=replace)
    paths = write_schedule(schedule, out, study)
    click.echo(f"{len(schedule.participants)} participants, {len(schedule.trials)} trials "
               f"({schedule.scenario_design} scenario order, {schedule.condition_design} "
               f"condition order), seed {schedule.seed}")
    for note in schedule.notes:
        click.echo(f"note: {note}")
    for path in paths.values():
        click.echo(f"wrote {path}")
    state = "recorded in" if record.changed else "already recorded in"
    click.echo(f"schedule {state} {database_path(study, out)}")
