"""``evakit render trials|identification|gaits`` and ``evakit bench render``."""

from __future__ import annotations

from pathlib import Path

import click

from evakit._cli.options import config_argument, experiment_dir_option
from evakit._cli.overwrite import force_option
from evakit.errors import RenderError


def _stimulus_options(unit: str):
    """The options ``render trials`` and ``render identification`` share (``unit``: what
    the parallel processes render, for the ``--jobs`` help)."""
    options = [
        experiment_dir_option(),
        click.option("--width", type=click.IntRange(16), default=None,
                     help="Frame width in pixels, even [default: study render.width]."),
        click.option("--height", type=click.IntRange(16), default=None,
                     help="Frame height in pixels, even [default: study render.height]."),
        click.option("--fps", type=click.FloatRange(min=1), default=None,
                     help="Frames per second [default: study render.fps]."),
        click.option("--duration", type=click.FloatRange(min=0, min_open=True), default=None,
                     help="Seconds per stimulus [default: render.duration_s, else the whole "
                          "trial]."),
        click.option("-j", "--jobs", type=click.IntRange(1), default=1, show_default=True,
                     help=f"{unit} rendered in parallel processes."),
    ]

    def decorate(func):
        for option in reversed(options):
            func = option(func)
        return func

    return decorate


def _look_options(func):
    """``--no-shadows`` and ``--no-progress``."""
    func = click.option("--no-progress", is_flag=True, help="Hide the progress bar.")(func)
    return click.option("--no-shadows", is_flag=True,
                        help="Skip the shadow pass (1.6-2x faster on CPU).")(func)


@click.command("trials")
@config_argument()
@_stimulus_options("Trials")
@click.option("--only", multiple=True, metavar="STIMULUS",
              help="Render only these stimuli (e.g. crossing__eva-g); repeatable.")
@click.option("--simulate-missing", is_flag=True,
              help="Simulate missing trial manifests first (needs <exp>/gaits and gea.csv).")
@click.option("--recorded", is_flag=True,
              help="Render the live recordings of `evakit serve` instead (<scenario>__"
                   "<condition>__<participant>.npz with a pose track), from the recorded eye.")
@_look_options
@force_option(help="Replace an existing video, poster or stimuli.csv that evakit did not write "
                   "(without it the command refuses before rendering, exit 2; evakit's own "
                   "earlier output is replaced anyway).")
def trials_command(config, experiment_dir, width, height, fps, duration, jobs, only,
                   simulate_missing, recorded, no_shadows, no_progress, force):
    """Render every scenario x condition trial to an MP4 stimulus.

    Reads <exp>/trials/<scenario>__<condition>[__<participant>].npz (from `evakit simulate
    trial --all`) and writes <exp>/stimuli/<stimulus>.mp4, a poster .png and stimuli.csv
    (stimulus, scenario, condition, participant, file, sha256, frames, fps, width, height,
    seed), seen from the participant's eyes with the head-mounted field of view.

    \b
    Example:
      evakit render trials configs/eva2019.yaml --width 640 --height 360 --jobs 2
      evakit render trials configs/eva2019.yaml --only crossing__eva-g --duration 5
      evakit render trials configs/eva2019.yaml --recorded --only crossing__eva-g__P01
    """
    from evakit.config import load_study
    from evakit.contracts.layout import ExperimentDir
    from evakit.flows.stages import render_trial_stimuli

    if recorded and simulate_missing:
        raise click.UsageError("--recorded renders what was recorded; drop --simulate-missing")
    study = load_study(config)
    exp = ExperimentDir.for_study(study.name, experiment_dir)
    made = render_trial_stimuli(study, exp, only=only, simulate_missing=simulate_missing,
                                recorded=recorded, force=force,
                                jobs=jobs, progress=not no_progress, width=width,
                                height=height, fps=fps, duration_s=duration,
                                shadows=not no_shadows)
    if made.simulated:
        click.echo(f"simulated {len(made.simulated)} missing trial manifest(s)")
    rows, options = made.listed, made.options
    frames = sum(int(r["frames"]) for r in rows)
    click.echo(f"rendered {len(rows)} stimuli ({frames} frames, {options.width}x"
               f"{options.height} at {options.fps:g} fps) to {exp.stimuli}; index {made.index}")


@click.command("identification")
@config_argument()
@_stimulus_options("Agents")
@click.option("--simulate-missing", is_flag=True,
              help="Simulate missing agent manifests first (needs <exp>/gaits and gea.csv).")
@_look_options
@force_option(help="Replace an existing video, poster or stimuli.csv that evakit did not write "
                   "(without it the command refuses before rendering, exit 2; evakit's own "
                   "earlier output is replaced anyway).")
def identification_command(config, experiment_dir, width, height, fps, duration, jobs,
                           simulate_missing, no_shadows, no_progress, force):
    """Render the emotion identification agents (id01..id08), one stimulus each.

    Each agent walks alone in the identification scenario (identification.scenario, default
    the first) with EVA-G gait + gaze and its planned emotion and gender. Reads
    <exp>/trials/identification__<agent>.npz (simulated here with --simulate-missing) and
    writes <exp>/stimuli/identification__<agent>.mp4 + .png, adding their rows (condition
    identification:<emotion>) to stimuli.csv and keeping the other rows.

    \b
    Example:
      evakit render identification configs/eva2019.yaml --simulate-missing
      evakit render identification configs/eva2019.yaml --width 640 --height 360 --jobs 2
    """
    from evakit.config import load_study
    from evakit.contracts.layout import ExperimentDir
    from evakit.flows.stages import render_identification_stimuli

    study = load_study(config)
    exp = ExperimentDir.for_study(study.name, experiment_dir)
    made = render_identification_stimuli(study, exp, simulate_missing=simulate_missing,
                                         force=force,
                                         jobs=jobs, progress=not no_progress, width=width,
                                         height=height, fps=fps, duration_s=duration,
                                         shadows=not no_shadows)
    if made.simulated:
        click.echo(f"simulated {len(made.simulated)} missing identification manifest(s)")
    rows, options = made.rows, made.options
    frames = sum(int(r["frames"]) for r in rows)
    click.echo(f"rendered {len(rows)} identification stimuli ({frames} frames, "
               f"{options.width}x{options.height} at {options.fps:g} fps) to {exp.stimuli}; "
               f"index {made.index}")


@click.command("gaits")
@click.argument("library", required=False,
                type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("-o", "--out-dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Output folder [default: gait_clips/ in -e DIR, else <LIBRARY>/../gait_clips].")
@experiment_dir_option("Experiment directory: LIBRARY defaults to its gaits/, the clips go to "
                       "its gait_clips/.")
@click.option("--limit", type=click.IntRange(1), default=None,
              help="Render only the first N gaits of the library.")
@click.option("--width", type=click.IntRange(16), default=360, show_default=True)
@click.option("--height", type=click.IntRange(16), default=480, show_default=True)
@click.option("--fps", type=click.FloatRange(min=1), default=30.0, show_default=True)
@click.option("--duration", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Seconds per clip [default: the whole gait].")
@_look_options
@force_option(help="Replace an existing output file that evakit did not write (without it "
                   "the command refuses, exit 2; evakit's own earlier output is replaced "
                   "anyway), and remove the clips of other gaits evakit wrote there before "
                   "(e.g. with a larger --limit) that are unchanged since.")
def gaits_command(library, out_dir, experiment_dir, limit, width, height, fps, duration,
                  no_shadows, no_progress, force):
    """Render one short clip per gait, seen from in front of the walker, plus a contact sheet.

    Writes <OUT>/<gait_id>.mp4 and .png, gait_clips.csv and contact_sheet.png (the
    visualisations shown to raters in the perception study, the EVA paper's Fig. 3).

    \b
    Example:
      evakit render gaits experiments/eva2019/gaits --limit 12
      evakit render gaits experiments/eva2019/gaits -o clips --duration 3
    """
    from evakit.contracts.layout import ExperimentDir
    from evakit.gait.library import load_library
    from evakit.render.gaits import GaitClipOptions, render_gaits, stale_gait_clips

    if width % 2 or height % 2:
        raise RenderError(f"--width and --height must be even, got {width}x{height}",
                          bad_input=True)
    exp = ExperimentDir(experiment_dir) if experiment_dir is not None else None
    if library is None:
        if exp is None:
            raise click.UsageError("give LIBRARY or the experiment directory with -e DIR")
        library = exp.gaits
    gaits = list(load_library(library))
    if limit:
        gaits = gaits[:limit]
    if not gaits:
        raise RenderError(f"{library}: the gait library is empty", bad_input=True)
    out = out_dir or (exp or ExperimentDir(library.parent)).gait_clips
    opts = GaitClipOptions(width=width, height=height, fps=fps, duration_s=duration,
                           shadows=not no_shadows)
    stale = stale_gait_clips(out, [g.gait_id for g in gaits])
    rows = render_gaits(gaits, out, opts, progress=not no_progress, force=force,
                        remove_stale=force)
    click.echo(f"rendered {len(rows)} gait clips to {out}; contact sheet "
               f"{out / 'contact_sheet.png'}")
    if stale:
        gaits_of = len({p.stem for p in stale})
        if force:
            click.echo(f"removed {len(stale)} file(s) of {gaits_of} gait(s) that an earlier "
                       f"run wrote to {out} and this one did not (evakit's own, unchanged)")
        else:
            click.echo(f"note: {len(stale)} file(s) of {gaits_of} gait(s) from an earlier run "
                       f"stay in {out} (not in this run's gait_clips.csv), e.g. "
                       f"{stale[0].name}; pass --force to remove them (only files evakit "
                       "wrote and that are unchanged since are removed)")


@click.command("render")
@click.option("--quick", is_flag=True, help="Fewer frames and repeats.")
@click.option("--agents", type=click.IntRange(1), default=8, show_default=True)
@click.option("--width", type=click.IntRange(16), default=640, show_default=True)
@click.option("--height", type=click.IntRange(16), default=480, show_default=True)
def bench_command(quick, agents, width, height):
    """Frames/s of evakit's renderer vs bare pyrender calls on the same scene.

    \b
    Example:
      evakit bench render --quick
      evakit bench render --agents 16 --width 1280 --height 720
    """
    from evakit.render.bench import format_rows, run_bench

    click.echo(format_rows(run_bench(quick=quick, n_agents=agents, width=width,
                                     height=height)))
