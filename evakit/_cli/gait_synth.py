"""``evakit gait synth``: write a library of procedural emotional gaits."""

from __future__ import annotations

from pathlib import Path

import click

from evakit._cli.errors import os_errors_as
from evakit._cli.options import config_option, experiment_dir_option, seed_option
from evakit._cli.overwrite import force_option
from evakit.contracts.emotions import EMOTIONS
from evakit.errors import GaitError

DEFAULT_STUDY = "eva2019"
"""The study whose experiment directory takes the library when neither --config nor -e is given."""


@click.command("synth")
@click.option(
    "--n",
    "n",
    type=click.IntRange(min=1),
    default=None,
    help="Number of gaits [default: the config's gaits.library_size, else 342].",
)
@seed_option("Random seed [default: the config's seed, else 0].")
@click.option(
    "-o",
    "--output",
    "output",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Library folder [default: <experiment dir>/gaits].",
)
@config_option("Study config (a YAML file or a built-in study's name): takes seed, library "
               "size and experiment dir.")
@experiment_dir_option(
    "Experiment directory [default: experiments/<study name>/, else experiments/eva2019/]."
)
@click.option(
    "--fps",
    type=click.FloatRange(min=1.0, max=1000.0),
    default=30.0,
    show_default=True,
    help="Frame rate.",
)
@click.option(
    "--strides",
    "n_strides",
    type=click.IntRange(min=1, max=20),
    default=2,
    show_default=True,
    help="Whole strides per looping clip.",
)
@force_option(help="Replace an index.csv or <gait_id>.npz in the library folder that evakit "
                   "did not write (without it the command refuses, exit 2; evakit's own "
                   "library files are replaced anyway).")
@os_errors_as(GaitError)
def synth_command(
    n: int | None,
    seed: int | None,
    output: Path | None,
    config: Path | None,
    experiment_dir: Path | None,
    fps: float,
    n_strides: int,
    force: bool,
) -> None:
    """Synthesise a library of emotional walking gaits (index.csv + one .npz a gait).

    Each gait walks along +Z for a whole number of strides and loops seamlessly; styles follow
    docs/gait-synthesis.md (happy, angry, sad, neutral prototypes, blends and weak gaits).

    \b
    Examples:
      evakit gait synth
      evakit gait synth --n 40 --seed 3 -o /tmp/gaits
      evakit gait synth --config configs/eva2019.yaml
    """
    from evakit.contracts.layout import ExperimentDir
    from evakit.flows.stages import synthesize_gait_library

    study = None
    if config is not None:
        from evakit.config import load_study

        study = load_study(config)
    if n is None:
        n = study.gaits.library_size if study is not None else 342
    if seed is None:
        seed = study.seed if study is not None else 0
    exp = ExperimentDir.for_study(study.name if study is not None else DEFAULT_STUDY,
                                  experiment_dir)
    out = output if output is not None else exp.gaits
    made = synthesize_gait_library(out, n=n, seed=seed, fps=fps, n_strides=n_strides,
                                   config=config, force=force)
    gaits, elapsed = made.gaits, made.seconds

    click.echo(f"synthesised {len(gaits)} gaits in {elapsed:.2f} s (seed {seed}) -> {out}")
    click.echo(
        f"{'emotion':<8} {'gaits':>5} {'proto':>5} {'blend':>5} {'weak':>5} {'speed m/s':>9}"
    )
    for emotion in EMOTIONS:
        sub = [g.meta for g in gaits if g.meta["intended_emotion"] == emotion]
        if not sub:
            continue
        kinds = [m["kind"] for m in sub]
        speed = sum(m["speed_mps"] for m in sub) / len(sub)
        click.echo(
            f"{emotion:<8} {len(sub):>5} {kinds.count('prototype'):>5} "
            f"{kinds.count('blend'):>5} {kinds.count('weak'):>5} {speed:>9.2f}"
        )
