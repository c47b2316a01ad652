"""``evakit power``."""

from __future__ import annotations

import click

from evakit._cli.errors import os_errors_as
from evakit._cli.options import seed_option
from evakit.errors import PowerError


@click.command("power")
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("--participants", "participants_spec", default=None, metavar="N|A,B|START:STOP:STEP",
              help="Participant counts: 30, 20,30,40 or 10:60:2 (inclusive; default: the "
                   "config's participants.count).")
@click.option("--reps", type=click.IntRange(min=1), default=10_000, show_default=True,
              help="Simulated studies per participant count.")
@seed_option()
@click.option("-o", "--output-dir", type=click.Path(file_okay=False), default=None,
              help="Output directory (default: reports/<study name>/power/).")
@click.option("--pilot", type=click.Path(exists=True, dir_okay=False), default=None,
              help="Pilot answers (long-format CSV) to estimate the effects from, instead of "
                   "the config's simulation.responses.")
@os_errors_as(PowerError)
def power_command(config: str, participants_spec: str | None, reps: int, seed: int | None,
                  output_dir: str | None, pilot: str | None) -> None:
    """Power of the study's tests by simulation, per participant count.

    Simulates the study REPS times per participant count with the simulated-participant
    model, runs the report's tests (Friedman per scenario x item, post hoc Wilcoxon pairs
    corrected as in study.analysis, gated by the Friedman test) on every replicate, and
    writes power.csv (power and Monte Carlo SE per count x cell x test), power_primary.csv
    (smallest count reaching study.power.target for each primary contrast), power_curves.png
    and .svg, and power.json (settings and model).

    \b
    Example:
      evakit power configs/eva2019.yaml --participants 12:60:6 --reps 2000
      evakit power configs/eva2019.yaml --participants 30 --pilot pilot.csv -o power/
    """
    import json
    import sys
    import time

    from evakit.config import load_study
    from evakit.contracts.layout import report_dir
    from evakit.errors import ConfigError, PowerError
    from evakit.power.power import parse_participants, power_analysis, power_figure

    study = load_study(config)
    counts = (parse_participants(participants_spec) if participants_spec is not None
              else (study.participants.count,))
    model = None
    source = "config simulation.responses"
    if pilot is not None:
        import pandas as pd

        from evakit.participants.responses import OrdinalModel

        try:
            frame = pd.read_csv(pilot)
        except (OSError, ValueError) as exc:
            raise PowerError(f"--pilot {pilot}: cannot read it as CSV ({exc}).",
                             bad_input=True) from exc
        try:
            model = OrdinalModel.fit(frame, study)
        except ConfigError as exc:
            raise PowerError(f"--pilot {pilot}: {exc.message}", bad_input=True) from exc
        source = f"fitted to pilot {pilot}"
    out = report_dir(study.name, None) / "power" if output_dir is None else report_dir(
        study.name, output_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    # off a terminal click prints only the bare label: show the bar on terminals only
    with click.progressbar(length=len(counts), label="participant counts",
                           file=sys.stderr, hidden=not sys.stderr.isatty()) as bar:
        result = power_analysis(study, counts, reps=reps, seed=seed, model=model,
                                progress=lambda n: bar.update(1))
    elapsed = time.perf_counter() - t0
    from evakit.contracts.csv_out import write_frame

    write_frame(result.table, out / "power.csv", index=False)
    write_frame(result.primary, out / "power_primary.csv", index=False)
    figures = power_figure(result, out / "power_curves")
    meta = {
        "study": study.name, "config": str(config), "participants": list(result.participants),
        "reps": result.reps, "seed": result.seed, "alpha": result.alpha,
        "correction": result.correction, "p_method": result.p_method,
        "posthoc_requires_omnibus": result.posthoc_requires_omnibus,
        "target": result.target, "counterbalancing_cycle": result.cycle,
        "model_source": source, "model": result.model, "notes": list(result.notes),
        "seconds": round(elapsed, 3),
    }
    (out / "power.json").write_text(json.dumps(meta, indent=2) + "\n")
    click.echo(f"{len(counts)} participant count(s) x {reps} replicates in {elapsed:.1f} s "
               f"(model: {source}; counterbalancing cycle {result.cycle or 'none'})")
    for row in result.primary.itertuples():
        where = f"{row.scenario} {row.item} {row.a} vs {row.b}"
        if row.n_required is None or str(row.n_required) == "<NA>":
            click.echo(f"  {where}: power {row.target} not reached (max {row.max_power:.3f} "
                       f"at n = {row.max_participants})")
        else:
            mark = "" if row.balanced else f" (not a multiple of {result.cycle})"
            click.echo(f"  {where}: n = {row.n_required}{mark}, power {row.power_at_n:.3f} "
                       f"+- {row.se_at_n:.3f}")
    for note in result.notes:
        click.echo(f"note: {note}")
    for path in (out / "power.csv", out / "power_primary.csv", *figures, out / "power.json"):
        click.echo(f"wrote {path}")
