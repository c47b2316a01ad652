"""PNG figures of the association and the classifier (matplotlib, headless Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from evakit.contracts.emotions import display_name

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def plot_distribution(distribution: pd.DataFrame, path: str | Path) -> Path:
    """Bar chart of the label distribution (the paper's Fig. 4), percent of expressive gaits."""
    plt = _pyplot()
    rows = distribution[distribution["label"] != "not_expressive"]
    fig, ax = plt.subplots(figsize=(5, 3.5), dpi=120)
    bars = ax.bar([display_name(str(x)) for x in rows["label"]], rows["percent"], color="0.45")
    for bar, n in zip(bars, rows["n"], strict=True):
        ax.annotate(
            f"{bar.get_height():.1f}% (n={n})",
            (bar.get_x() + bar.get_width() / 2, bar.get_height()),
            ha="center",
            va="bottom",
            fontsize=8,
        )
    rest = distribution[distribution["label"] == "not_expressive"]
    n_rest = int(rest["n"].iloc[0]) if len(rest) else 0
    ax.set_ylabel("gaits (% of expressive)")
    ax.set_title(f"Emotion distribution ({n_rest} gaits not expressive)", fontsize=10)
    ax.set_ylim(0, max(10.0, float(rows["percent"].max()) * 1.2))
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def plot_matrix(
    matrix: pd.DataFrame,
    path: str | Path,
    *,
    title: str,
    fmt: str = "{:.3f}",
    vmin: float | None = None,
    vmax: float | None = None,
    cmap: str = "RdBu_r",
    xlabel: str = "",
    ylabel: str = "",
) -> Path:
    """A labelled heat map with the value printed in each cell."""
    plt = _pyplot()
    values = matrix.to_numpy(dtype=float)
    fig, ax = plt.subplots(figsize=(4.8, 4.0), dpi=120)
    image = ax.imshow(values, cmap=cmap, vmin=vmin, vmax=vmax)
    ax.set_xticks(range(values.shape[1]), [display_name(str(c)) for c in matrix.columns])
    ax.set_yticks(range(values.shape[0]), [display_name(str(c)) for c in matrix.index])
    for i in range(values.shape[0]):
        for j in range(values.shape[1]):
            ax.text(j, i, fmt.format(values[i, j]), ha="center", va="center", fontsize=8)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    fig.colorbar(image, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def plot_correlation(correlation: pd.DataFrame, path: str | Path) -> Path:
    """Heat map of the correlation between emotion responses (the paper's Table 1)."""
    return plot_matrix(
        correlation, path, title="Correlation between emotion responses", vmin=-1, vmax=1
    )


def plot_confusion(percent: pd.DataFrame, path: str | Path) -> Path:
    """Heat map of a row-percentage confusion matrix (rows = label, columns = prediction)."""
    return plot_matrix(
        percent,
        path,
        title="PEP cross-validated confusion (row %)",
        fmt="{:.1f}",
        vmin=0,
        vmax=100,
        cmap="Greys",
        xlabel="predicted",
        ylabel="label",
    )
