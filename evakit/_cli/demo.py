"""``evakit demo``: the whole EVA study flow, end to end, on simulated participants.

Every stage is the same click command a researcher would type, run in this process in
order, so the demo shows (and tests) the real flow: stages talk through the files and the
study database they write.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import click

from evakit._cli.options import experiment_dir_option
from evakit.contracts.demo_dir import claim_demo_directory
from evakit.errors import EvakitError

DEFAULT_STUDY = "eva2019"
"""The built-in study the demo runs (:func:`evakit.config.builtin.builtin_config`)."""


@dataclass
class DemoSettings:
    """Sizes of a demo run (the defaults give a full-size study with short, small clips)."""

    config: str | Path = DEFAULT_STUDY
    """A study config file, or the name of a built-in study."""
    experiment_dir: Path | None = None
    report_dir: Path | None = None
    participants: int | None = None
    gaits: int | None = None
    width: int = 640
    height: int = 360
    fps: float = 15.0
    duration: float | None = 4.0
    """Seconds of each rendered stimulus; None renders the whole trial."""
    jobs: int = 2
    render: bool = True
    shadows: bool = False
    force: bool = False
    """Use an experiment directory the demo did not make (no demo marker file)."""
    trial_duration: float | None = None


@dataclass
class StageTime:
    """How long one stage took."""

    name: str
    seconds: float


@dataclass
class DemoResult:
    """Where the demo wrote things, how long each stage took, and the headline numbers."""

    experiment_dir: Path
    report_dir: Path
    stages: list[StageTime] = field(default_factory=list)
    summary: list[str] = field(default_factory=list)

    @property
    def report_html(self) -> Path:
        """The self-contained HTML report."""
        return self.report_dir / "report.html"


def run_demo(settings: DemoSettings, *, echo: Callable[[str], None] = click.echo) -> DemoResult:
    """Run every stage of the EVA study flow.

    Parameters
    ----------
    settings : DemoSettings
        Config, output folders and sizes.
    echo : callable, optional
        Where progress lines go (default: ``click.echo``).

    Returns
    -------
    DemoResult
    """
    from evakit._cli.root import cli
    from evakit.config import find_study_config, load_study
    from evakit.contracts.layout import ExperimentDir, report_dir

    config_path = find_study_config(settings.config)
    study = load_study(config_path)
    root = ExperimentDir.for_study(study.name, settings.experiment_dir).root
    _clear_simulated_database(ExperimentDir(root).database, delete=False)  # real: refuse
    claim_demo_directory(root, force=settings.force)  # only a directory the demo made
    layout = ExperimentDir(root).mkdir()
    exp = layout.root
    out = report_dir(study.name, settings.report_dir)
    _clear_simulated_database(layout.database)
    config = str(config_path)
    result = DemoResult(experiment_dir=exp, report_dir=out)
    n_part = [] if settings.participants is None else ["--participants", str(settings.participants)]
    n_gaits = [] if settings.gaits is None else ["--n", str(settings.gaits)]
    trial_len = [] if settings.trial_duration is None else ["--duration",
                                                             str(settings.trial_duration)]
    e = ["-e", str(exp)]

    stages: list[tuple[str, list[list[str]]]] = [
        ("validate config", [["validate", config]]),
        ("schedule", [["schedule", config, *e, *n_part, "--force"]]),
        ("synthesise gait library", [["gait", "synth", "--config", config, *e, *n_gaits]]),
        ("gait features", [["gait", "features", *e]]),
        ("simulated perception study", [["simulate", "ratings", "-c", config, *e, "--force"]]),
        ("gait-emotion association", [["gea", "label", "-c", config, *e]]),
        ("PEP classifier (10-fold CV + train)", [
            ["gea", "evaluate", *e],
            ["gea", "train", *e],
        ]),
        ("simulate trials", [["simulate", "trial", config, "--all", *e, *trial_len]]),
    ]
    if settings.render:
        look = ["--width", str(settings.width), "--height", str(settings.height), "--fps",
                f"{settings.fps:g}",
                *([] if settings.duration is None else ["--duration", f"{settings.duration:g}"]),
                "--jobs", str(settings.jobs), *([] if settings.shadows else ["--no-shadows"])]
        stages.append(("render stimuli", [
            ["render", "trials", config, *e, *look],
            ["render", "identification", config, *e, "--simulate-missing", *look],
        ]))
    stages += [
        ("simulated participants", [["simulate", "responses", config, *e, *n_part,
                                     "--force"]]),
        ("ingest into study database", [
            ["ingest", "responses", str(layout.responses), "--config", config, *e],
            ["ingest", "identification", str(layout.identification_responses), "--config",
             config, *e],
            ["ingest", "ratings", str(layout.ratings), "--config", config, *e],
        ]),
        ("report", [["report", config, *e, "-o", str(out)]]),
    ]
    total = len(stages)
    for k, (name, commands) in enumerate(stages, start=1):
        echo(click.style(f"[{k}/{total}] {name}", bold=True))
        t0 = time.perf_counter()
        for args in commands:
            echo(click.style(f"  $ evakit {' '.join(args)}", dim=True))
            cli.main(args=args, prog_name="evakit", standalone_mode=False)
        seconds = time.perf_counter() - t0
        result.stages.append(StageTime(name, seconds))
        echo(f"  ({seconds:.1f} s)")
    result.summary = summarise(exp, out)
    return result


def _clear_simulated_database(db: Path, *, delete: bool = True) -> None:
    """Delete a previous demo's database; refuse if it holds answers that were not simulated.

    A demo starts from scratch (its answers are simulated anew), but it must never wipe a real
    study's answers because someone pointed it at that study's experiment directory.
    """
    if not db.exists():
        return
    from evakit.store.database import read_ingests

    ingests = read_ingests(db)
    real = ingests[~ingests["simulated"].astype(bool)] if len(ingests) else ingests
    if len(real):
        files = ", ".join(sorted(set(real["file_name"].astype(str))))
        raise EvakitError(
            f"{db} holds answers that were not simulated (ingested from {files}); the demo "
            "starts from an empty database and would delete them. Give the demo another "
            "experiment directory with -e DIR.",
            bad_input=True,
        )
    if not delete:
        return
    for suffix in ("", "-wal", "-shm"):
        Path(f"{db}{suffix}").unlink(missing_ok=True)


def summarise(exp: Path, out: Path) -> list[str]:
    """The demo's five-line summary, read back from the files the stages wrote."""
    import pandas as pd

    friedman = pd.read_csv(out / "friedman.csv")
    wilcoxon = pd.read_csv(out / "wilcoxon.csv")
    accuracy = pd.read_csv(out / "identification_accuracy.csv")
    overall = accuracy.loc[accuracy["emotion"] == "overall", "accuracy"].iloc[0]
    sig = friedman[friedman["significant"].astype(bool)]
    n_cells = len(friedman)
    not_sig = friedman[~friedman["significant"].astype(bool)]
    not_listed = ", ".join(f"{r.scenario} {r.item}" for r in not_sig.itertuples())
    lines = [
        f"Friedman tests significant: {len(sig)} of {n_cells} scenario x item cells"
        + (f" (not: {not_listed})" if 0 < len(not_sig) <= 4 else ""),
        f"Post hoc Wilcoxon pairs significant after Bonferroni: "
        f"{int(wilcoxon['significant'].astype(bool).sum())} of {len(wilcoxon)}",
        f"Emotion identification accuracy: {overall:.2f} % (paper: 70.83 %)",
    ]
    from evakit.contracts.layout import ExperimentDir

    pep = _pep_accuracy(ExperimentDir(exp).pep)
    if pep is not None:
        lines.append(f"PEP classifier 10-fold CV accuracy: {pep:.2f} % (paper: 70.04 %)")
    gea = pd.read_csv(ExperimentDir(exp).gea)
    expressive = gea["label"].notna().sum()
    lines.append(f"Gait-emotion association: {expressive} of {len(gea)} gaits expressive "
                 f"(paper: 321 of 342)")
    return lines


def _pep_accuracy(pep_dir: Path) -> float | None:
    """Cross-validated accuracy (%) of the full-feature PEP model, from pep_accuracy.csv."""
    import pandas as pd

    table = pd.read_csv(pep_dir / "pep_accuracy.csv")
    row = table.loc[table["method"] == "pep", "accuracy"]
    return None if row.empty else 100 * float(row.iloc[0])


@click.command("demo")
@click.option("-c", "--config", type=click.Path(dir_okay=False, path_type=Path),
              default=DEFAULT_STUDY, show_default="eva2019, built in",
              help="Study config: a YAML file or a built-in study's name.")
@experiment_dir_option()
@click.option("-o", "--output-dir", type=click.Path(file_okay=False, path_type=Path),
              default=None, help="Report folder [default: reports/<study name>/].")
@click.option("--participants", type=click.IntRange(min=2), default=None,
              help="Participants [default: the config's (30)].")
@click.option("--gaits", type=click.IntRange(min=40), default=None,
              help="Gaits in the synthetic library [default: the config's (342)].")
@click.option("--full-size", is_flag=True,
              help="Render stimuli at the config's size, frame rate and trial length.")
@click.option("--width", type=click.IntRange(min=16), default=640, show_default=True,
              help="Stimulus width (16:9 with --height keeps the config's field of view).")
@click.option("--height", type=click.IntRange(min=16), default=360, show_default=True)
@click.option("--fps", type=click.FloatRange(min=1), default=15.0, show_default=True)
@click.option("--duration", type=click.FloatRange(min=0.1), default=4.0, show_default=True,
              help="Seconds of each rendered stimulus.")
@click.option("--trial-duration", type=click.FloatRange(min=0.5), default=None,
              help="Seconds of each simulated trial [default: the layout's].")
@click.option("-j", "--jobs", type=click.IntRange(min=1), default=2, show_default=True,
              help="Parallel render processes.")
@click.option("--no-render", is_flag=True, help="Skip rendering the stimuli.")
@click.option("--shadows", is_flag=True,
              help="Render shadows (about twice the render time; on with --full-size).")
@click.option("--force", is_flag=True,
              help="Use an experiment directory the demo did not make (its schedule, answers "
                   "and database are replaced).")
def demo_command(config: Path, experiment_dir: Path | None, output_dir: Path | None,
                 participants: int | None, gaits: int | None, full_size: bool, width: int,
                 height: int, fps: float, duration: float, trial_duration: float | None,
                 jobs: int, no_render: bool, shadows: bool, force: bool) -> None:
    """Run the EVA study of the paper end to end on simulated participants.

    Schedule, synthetic gait library, simulated perception study, gait-emotion association
    and classifier evaluation, trial simulation, stimulus rendering (short small clips by
    default, --full-size for the config's), simulated participants, ingestion into the study
    database and the report. Prints the time of each stage and where report.html is.
    It works only in an experiment directory it made itself (marked by a .evakit-demo file)
    or a new or empty one, unless --force.

    \b
    Examples:
      evakit demo
      evakit demo -e /tmp/eva -o /tmp/eva-report --participants 12 --gaits 120
    """
    if full_size:
        from evakit.config import load_study

        study = load_study(config)
        width, height, fps = study.render.width, study.render.height, float(study.render.fps)
        duration = study.render.duration_s  # None: the whole trial
        shadows = True
    settings = DemoSettings(
        config=config, experiment_dir=experiment_dir, report_dir=output_dir,
        participants=participants, gaits=gaits, width=width, height=height, fps=fps,
        duration=duration, jobs=jobs, render=not no_render, shadows=shadows,
        trial_duration=trial_duration, force=force,
    )
    t0 = time.perf_counter()
    result = run_demo(settings)
    total = time.perf_counter() - t0
    click.echo("")
    click.echo(click.style("Stage times", bold=True))
    for stage in result.stages:
        click.echo(f"  {stage.name:<40} {stage.seconds:7.1f} s")
    click.echo(f"  {'total':<40} {total:7.1f} s")
    click.echo("")
    click.echo(click.style("Summary (simulated participants)", bold=True))
    for line in result.summary:
        click.echo(f"  {line}")
    click.echo("")
    click.echo(f"Report: {result.report_html.resolve()}")
