"""``evakit simulate responses``: simulated questionnaire and identification answers."""

from __future__ import annotations

import click

from evakit._cli.errors import os_errors_as
from evakit._cli.options import config_argument, experiment_dir_option, seed_option
from evakit._cli.overwrite import force_option
from evakit.errors import SimulationError


@click.command("responses")
@config_argument()
@experiment_dir_option()
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Answer file (.csv, or .xlsx for long/wide; default: in the experiment "
                   "directory, responses.csv / responses_wide.csv / qualtrics_export.csv).")
@click.option("--identification-output", type=click.Path(dir_okay=False), default=None,
              help="Identification answers (long/wide; default: identification_<output name> "
                   "beside the output). The Qualtrics layout holds both in one export.")
@seed_option()
@click.option("--format", "layout", type=click.Choice(["long", "wide", "qualtrics"]),
              default="long", show_default=True, help="Layout of the answer files.")
@click.option("--participants", type=click.IntRange(min=1), default=None,
              help="Simulate the first N participants of the schedule only.")
@force_option("answer files (the outputs)")
@os_errors_as(SimulationError)
def responses_command(config, experiment_dir, output, identification_output, seed, layout,
                      participants, force) -> None:
    """Simulate participants' questionnaire and identification answers.

    Answers follow the experiment's schedule.csv / identification.csv (or, when there is
    none yet, the schedule 'evakit schedule' would write). Questionnaire answers come from an
    ordinal probit model with participant intercepts, item, scenario and condition effects
    (simulation.responses; for eva2019 the model fitted to the paper's Tables 3 and 5,
    configs/eva2019.response-model.yaml); identification answers from a confusion profile
    (simulation.identification, default the paper's Table 4). Every file gets a
    <file>.provenance.json sidecar marking it as simulated. Existing answer files are never
    replaced without --force.

    \b
    Example:
      evakit simulate responses configs/eva2019.yaml --seed 7
      evakit simulate responses configs/eva2019.yaml --format qualtrics
      evakit ingest responses experiments/eva2019/qualtrics_export.csv \\
          --config configs/eva2019.yaml
    """
    from evakit.config import load_study
    from evakit.contracts.layout import ExperimentDir
    from evakit.flows.stages import simulate_answers

    study = load_study(config)
    exp = ExperimentDir.for_study(study.name, experiment_dir)
    made = simulate_answers(study, exp, seed=seed, layout=layout, participants=participants,
                            output=output, identification_output=identification_output,
                            force=force)
    n_missing = made.n_trials * len(study.item_ids) - len(made.responses)
    click.echo(
        f"simulated {made.n_participants} participants (seed {made.seed}, schedule: "
        f"{made.schedule_source}): {len(made.responses)} answers ({n_missing} missing), "
        f"{0 if made.identification is None else len(made.identification)} identification "
        "answers"
    )
    for path in made.written:
        click.echo(f"wrote {path}")
