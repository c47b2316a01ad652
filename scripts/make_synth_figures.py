"""Make the figures of docs/gait-synthesis.md (docs/figures/synth_*.png).

Usage: ``.venv/bin/python scripts/make_synth_figures.py [--mocap DIR] [-o docs/figures]``

- ``synth_prototypes.png``: side and front views of one prototype gait per emotion.
- ``synth_styles.png``: drawn speed, cadence, head pitch and arm swing per emotion (seed 0
  library), with the four acted Bandai-Namco walks marked.
- ``synth_bandai_features.png``: the 29 features of three default libraries (seeds 0-2) per
  emotion (box = quartiles, whiskers = min..max) with the real walks' values; needs the shared
  mocap folder (skipped with a message where it is absent).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
EMOTIONS = ("angry", "happy", "neutral", "sad")
COLOURS = {"angry": "#c0392b", "happy": "#e1a100", "neutral": "#7f8c8d", "sad": "#2e6da4"}


def prototypes(out: Path) -> Path:
    import matplotlib.pyplot as plt

    from evakit.gait.skeleton import BONES
    from evakit.gait.synth import synthesize_library

    gaits = synthesize_library(342, seed=0)
    pick = {}
    for g in gaits:
        m = g.meta
        if m["kind"] == "prototype" and 1.2 <= m["intensity"] <= 1.5 and m["gender"] == "male":
            pick.setdefault(m["intended_emotion"], g)
    fig, axes = plt.subplots(2, 4, figsize=(15, 7.5), gridspec_kw={"height_ratios": [1, 1.2]})
    for k, emotion in enumerate(EMOTIONS):
        g = pick[emotion]
        p = g.positions.astype(np.float64)
        ax = axes[0, k]
        step = max(1, g.frames // 14)
        for t in range(0, g.frames, step):
            for a, b in BONES:
                ax.plot(p[t, [a, b], 2], p[t, [a, b], 1], "-", color=COLOURS[emotion], lw=0.8)
        ax.set_aspect("equal")
        ax.set_title(
            f"{emotion}: {g.meta['speed_mps']:.2f} m/s, {g.meta['cadence_spm']:.0f} steps/min\n"
            f"head {g.meta['head_pitch_deg']:+.0f} deg, arm arc {g.meta['arm_swing_deg']:.0f} deg",
            fontsize=9,
        )
        ax.set_xlabel("Z (m, walking direction)")
        ax.set_ylabel("Y (m)")
        ax = axes[1, k]
        t = int(np.argmax(p[:, 6, 2] - p[:, 0, 2]))  # left hand most forward
        shift = 0.0
        for view, (ix, label) in enumerate(((0, "front (X)"), (2, "side (Z)"))):
            base = p[t, 0, ix]
            for a, b in BONES:
                ax.plot(
                    p[t, [a, b], ix] - base + shift,
                    p[t, [a, b], 1],
                    "-o",
                    color=COLOURS[emotion],
                    lw=1.5,
                    ms=2,
                )
            ax.text(shift, -0.08, label, ha="center", fontsize=8)
            shift += 0.9 if view == 0 else 0
        ax.set_aspect("equal")
        ax.set_ylim(-0.15, 1.9)
        ax.set_xticks([])
    fig.suptitle("Procedural prototypes (seed 0; frames of two strides, and one pose)")
    fig.tight_layout()
    path = out / "synth_prototypes.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _real_styles(mocap: Path):
    from evakit.gait.cycle import mean_speed, walk_cycle
    from evakit.gait.skeleton import HEAD, L_ELBOW, L_SHOULDER, NECK
    from evakit.gait.synth_validate import read_real_walks

    rows = {}
    for emotion, g in read_real_walks(mocap).items():
        p = g.positions.astype(np.float64)
        c = walk_cycle(p, g.fps)
        q = p[c.start : c.end]
        head = q[:, HEAD] - q[:, NECK]
        arm = q[:, L_ELBOW] - q[:, L_SHOULDER]
        flex = np.degrees(np.arctan2(arm[:, 2], -arm[:, 1]))
        rows[emotion] = {
            "speed_mps": mean_speed(p, g.fps),
            "cadence_spm": 120.0 / c.duration_s,
            "head_pitch_deg": float(np.degrees(np.arctan2(head[:, 2], head[:, 1])).mean()),
            "arm_swing_deg": float(flex.max() - flex.min()),
        }
    return rows


def styles(out: Path, mocap: Path | None) -> Path:
    import matplotlib.pyplot as plt

    from evakit.gait.synth import synthesize_library

    gaits = synthesize_library(342, seed=0)
    real = _real_styles(mocap) if mocap is not None else {}
    params = [
        ("speed_mps", "speed (m/s)"),
        ("cadence_spm", "cadence (steps/min)"),
        ("head_pitch_deg", "head pitch (deg, + = down)"),
        ("arm_swing_deg", "shoulder arc (deg)"),
    ]
    fig, axes = plt.subplots(1, 4, figsize=(15, 4))
    for ax, (key, label) in zip(axes, params, strict=True):
        data = [[g.meta[key] for g in gaits if g.meta["intended_emotion"] == e] for e in EMOTIONS]
        parts = ax.violinplot(data, showmedians=True)
        for body, emotion in zip(parts["bodies"], EMOTIONS, strict=True):
            body.set_facecolor(COLOURS[emotion])
            body.set_alpha(0.5)
        if real:
            ys = [real[e][key] for e in EMOTIONS]
            ax.plot(range(1, 5), ys, "k*", ms=11, label="Bandai-Namco (acted)")
        ax.set_xticks(range(1, 5), EMOTIONS)
        ax.set_title(label, fontsize=10)
    if real:
        axes[0].legend(fontsize=8, loc="upper right")
    fig.suptitle(
        "Drawn styles per intended emotion (342 gaits, seed 0; prototypes, blends and weak "
        "gaits); head pitch of the real walks measured on their own neck-head segment"
    )
    fig.tight_layout()
    path = out / "synth_styles.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def bandai_features(out: Path, mocap: Path) -> Path:
    import matplotlib.pyplot as plt

    from evakit.gait.features import FEATURES
    from evakit.gait.synth_validate import compare_with_real, read_real_walks, synth_feature_table

    table = compare_with_real(read_real_walks(mocap), synth_feature_table(342))
    fig, axes = plt.subplots(5, 6, figsize=(18, 14))
    for ax, feature in zip(axes.flat, FEATURES, strict=False):
        rows = table[table["feature"] == feature].set_index("emotion")
        for x, emotion in enumerate(EMOTIONS, start=1):
            r = rows.loc[emotion]
            c = COLOURS[emotion]
            ax.plot([x, x], [r["synth_min"], r["synth_max"]], "-", color=c, lw=1)
            ax.add_patch(
                plt.Rectangle(
                    (x - 0.25, r["synth_q25"]),
                    0.5,
                    r["synth_q75"] - r["synth_q25"],
                    color=c,
                    alpha=0.45,
                )
            )
            ax.plot([x - 0.25, x + 0.25], [r["synth_median"]] * 2, "-", color=c, lw=1.5)
            ax.plot(x, r["real"], "k*" if r["inside"] else "rx", ms=9)
        ax.set_xticks(range(1, 5), [e[:3] for e in EMOTIONS], fontsize=8)
        ax.set_title(feature, fontsize=8)
        ax.tick_params(axis="y", labelsize=7)
    for ax in list(axes.flat)[len(FEATURES) :]:
        ax.axis("off")
    inside = int(table["inside"].sum())
    fig.suptitle(
        f"The 29 features: synthesised (3 x 342 gaits, seeds 0-2; box = quartiles, line = "
        f"min..max) vs the four acted Bandai-Namco walks (*): {inside} of {len(table)} inside"
    )
    fig.tight_layout()
    path = out / "synth_bandai_features.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument(
        "--mocap", type=Path, default=REPO.parent / "shared" / "data" / "mocap" / "bandai-namco-1"
    )
    parser.add_argument("-o", "--output", type=Path, default=REPO / "docs" / "figures")
    args = parser.parse_args()
    args.output.mkdir(parents=True, exist_ok=True)
    mocap = args.mocap if args.mocap.is_dir() else None
    print(prototypes(args.output))
    print(styles(args.output, mocap))
    if mocap is None:
        print(f"skipped synth_bandai_features.png: {args.mocap} not found")
    else:
        print(bandai_features(args.output, mocap))


if __name__ == "__main__":
    main()
