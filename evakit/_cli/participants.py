"""``evakit simulate responses``: simulated questionnaire and identification answers."""

from __future__ import annotations

from pathlib import Path

import click

from evakit._cli.errors import os_errors_as
from evakit._cli.options import experiment_dir_option, seed_option
from evakit._cli.overwrite import force_option, refuse_to_replace
from evakit.errors import ConfigError, SimulationError


@click.command("responses")
@click.argument("config", type=click.Path(dir_okay=False))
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
    from evakit.contracts.layout import ExperimentDir, identification_answers_path
    from evakit.contracts.provenance import write_provenance
    from evakit.participants.identification_answers import simulate_identification
    from evakit.participants.responses import OrdinalModel, simulate_responses
    from evakit.store.writers import to_wide, write_qualtrics, write_table

    study = load_study(config)
    exp = ExperimentDir.for_study(study.name, experiment_dir)
    out = Path(output) if output else exp.answers(layout)
    if layout == "qualtrics" and out.suffix.lower() != ".csv":
        raise ConfigError(f"{out}: a Qualtrics export is written as .csv", bad_input=True)
    if layout == "qualtrics":
        targets = [out, out.with_name(out.stem + ".mapping.yaml")]
    else:
        targets = [out, Path(identification_output) if identification_output
                   else identification_answers_path(out)]
    refuse_to_replace(targets, force=force, what="answers")
    trials, plan, source = _schedule(study, exp, participants)
    seed = study.seed if seed is None else seed
    model = OrdinalModel.from_study(study)
    answers = simulate_responses(study, trials, seed=seed, model=model)
    ident = simulate_identification(study, plan, seed=seed) if plan is not None else None
    info = {
        "generator": "evakit simulate responses",
        "study": study.name,
        "config": str(study.source),
        "seed": seed,
        "layout": layout,
        "schedule": source,
        "model": {"responses": model.describe(),
                  "responses_source": _model_source(study),
                  "identification": _confusion_info(study)},
    }
    written: list[Path] = []
    if layout == "qualtrics":
        csv_path, mapping_path = write_qualtrics(answers, ident, out, study)
        written += [csv_path, mapping_path]
        write_provenance(csv_path, **info)
    else:
        frame = answers if layout == "long" else to_wide(answers, "responses")
        written.append(write_table(frame, out))
        write_provenance(out, **info)
        if ident is not None:
            ipath = (Path(identification_output) if identification_output
                     else identification_answers_path(out))
            iframe = ident if layout == "long" else to_wide(ident, "identification")
            written.append(write_table(iframe, ipath))
            write_provenance(ipath, **info)
    n_missing = len(trials) * len(study.item_ids) - len(answers)
    click.echo(
        f"simulated {trials['participant'].nunique()} participants (seed {seed}, schedule: "
        f"{source}): {len(answers)} answers ({n_missing} missing), "
        f"{0 if ident is None else len(ident)} identification answers"
    )
    for path in written:
        click.echo(f"wrote {path}")


def _schedule(study, exp, participants: int | None):
    """Trials and identification plan: the experiment's files, else a fresh build."""
    import pandas as pd

    sched = exp.schedule
    if sched.is_file():
        from evakit.design.schedule import read_schedule

        trials = read_schedule(sched)
        ident_path = exp.identification
        plan = (pd.read_csv(ident_path, dtype={"participant": str, "agent": str})
                if ident_path.is_file() else None)
        source = str(sched)
        if participants is not None:
            ids = list(dict.fromkeys(trials["participant"]))
            if participants > len(ids):
                raise ConfigError(
                    f"--participants {participants}: {sched} schedules only {len(ids)}",
                    bad_input=True,
                )
            keep = set(ids[:participants])
            trials = trials[trials["participant"].isin(keep)]
            if plan is not None:
                plan = plan[plan["participant"].isin(keep)]
    else:
        from evakit.design.schedule import build_schedule

        built = build_schedule(study, participants=participants)
        trials, plan = built.trials, built.identification
        source = f"build_schedule (seed {built.seed}; no {sched} yet)"
    return trials, plan, source


def _model_source(study) -> dict:
    """Where the response model comes from: the config, or a fitted file and its provenance."""
    from evakit.config.load import load_response_model_file
    from evakit.participants.model_file import model_file_path

    path = model_file_path(study)
    if path is None:
        return {"config": "simulation.responses"}
    fitted = load_response_model_file(path)
    return {"model_file": str(path), "provenance": fitted.provenance.model_dump()}


def _confusion_info(study) -> dict:
    from evakit.participants.identification_answers import confusion_matrix

    m = confusion_matrix(study)
    return {
        "family": "confusion profile (desired -> answer probabilities)",
        "default_table4": not study.simulation.identification.confusion,
        "probabilities": {
            d: {a: round(float(m[i, j]), 6) for j, a in enumerate(study.emotions)}
            for i, d in enumerate(study.emotions)
        },
    }
