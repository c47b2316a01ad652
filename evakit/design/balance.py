"""Balance checks of a schedule as written: position counts and first-order carryover."""

from __future__ import annotations

import pandas as pd

from evakit.config.schema import Study


def condition_position_counts(trials: pd.DataFrame, conditions) -> pd.DataFrame:
    """How often each condition appears at each within-block position, per scenario.

    Returns
    -------
    DataFrame
        Index ``(scenario, condition)``, one column per within-block position (1-based).
    """
    table = trials.groupby(["scenario", "condition", "trial"]).size().unstack("trial", fill_value=0)
    scen = list(dict.fromkeys(trials["scenario"]))
    idx = pd.MultiIndex.from_product([sorted(scen), list(conditions)],
                                     names=["scenario", "condition"])
    return table.reindex(idx, fill_value=0)


def scenario_block_counts(trials: pd.DataFrame, scenarios) -> pd.DataFrame:
    """How often each scenario is the block at each block position (counted per participant)."""
    blocks = trials.drop_duplicates(["participant", "block"])
    table = blocks.groupby(["scenario", "block"]).size().unstack("block", fill_value=0)
    return table.reindex(list(scenarios), fill_value=0)


def carryover_counts(trials: pd.DataFrame, *, factor: str, order) -> pd.DataFrame:
    """First-order carryover: how often level ``b`` directly follows level ``a``.

    For ``factor="condition"`` pairs are counted within blocks (consecutive trials of one
    scenario); for ``factor="scenario"`` between consecutive blocks.
    """
    order = list(order)
    counts = pd.DataFrame(0, index=pd.Index(order, name="previous"),
                          columns=pd.Index(order, name="next"))
    if factor == "condition":
        frame = trials.sort_values(["participant", "position"])
        for _, group in frame.groupby(["participant", "block"], sort=False):
            seq = list(group["condition"])
            for a, b in zip(seq, seq[1:], strict=False):
                counts.loc[a, b] += 1
    elif factor == "scenario":
        blocks = trials.drop_duplicates(["participant", "block"]).sort_values(
            ["participant", "block"])
        for _, group in blocks.groupby("participant", sort=False):
            seq = list(group["scenario"])
            for a, b in zip(seq, seq[1:], strict=False):
                counts.loc[a, b] += 1
    else:
        raise ValueError(f"factor must be 'condition' or 'scenario', got {factor!r}")
    return counts


def spread(table: pd.DataFrame) -> int:
    """Largest minus smallest count in a table (0 = perfectly even)."""
    values = table.to_numpy()
    return int(values.max() - values.min()) if values.size else 0


def off_diagonal_spread(table: pd.DataFrame) -> int:
    """Spread of a carryover table ignoring the diagonal (a level never follows itself)."""
    values = [table.iat[i, j] for i in range(len(table)) for j in range(len(table)) if i != j]
    return int(max(values) - min(values)) if values else 0


def balance_markdown(schedule, study: Study) -> str:
    """``balance.md``: the balance of a schedule as written, as Markdown tables."""
    trials = schedule.trials
    n = len(schedule.participants)
    out = [f"# Balance of the schedule of `{study.name}`", ""]
    out.append(f"- participants: {n}; seed: {schedule.seed}")
    out.append(f"- scenario order: {schedule.scenario_design} "
               f"({len(schedule.scenario_sequences) or 'random'} sequences)")
    out.append(f"- condition order within each scenario: {schedule.condition_design} "
               f"({len(schedule.condition_sequences) or 'random'} sequences)")
    if schedule.cycle:
        out.append(f"- every combination of sequences is used equally often when the participant "
                   f"count is a multiple of {schedule.cycle}")
    out.append("")
    if schedule.notes:
        out.append("**Imbalance:**")
        out.extend(f"- {note}" for note in schedule.notes)
    else:
        out.append("The schedule is balanced: every sequence is used equally often.")
    out.append("")

    pos = condition_position_counts(trials, study.condition_ids)
    out.append("## Conditions at each within-block position")
    out.append("")
    out.append("Count of participants per scenario, condition and trial position "
               "(spread max - min per scenario: "
               + ", ".join(f"{s} {spread(pos.loc[s])}" for s in pos.index.levels[0]) + ").")
    out.append("")
    out.extend(_md_table(pos.reset_index(), [str(c) for c in pos.columns],
                         lead=["scenario", "condition"]))
    out.append("")

    blk = scenario_block_counts(trials, study.scenario_ids)
    out.append("## Scenarios at each block position")
    out.append("")
    out.append(f"Spread max - min: {spread(blk)}.")
    out.append("")
    out.extend(_md_table(blk.reset_index(), [str(c) for c in blk.columns], lead=["scenario"]))
    out.append("")

    for factor, order, title in (
        ("condition", study.condition_ids, "Condition carryover (within blocks)"),
        ("scenario", study.scenario_ids, "Scenario carryover (between blocks)"),
    ):
        co = carryover_counts(trials, factor=factor, order=order)
        out.append(f"## {title}")
        out.append("")
        out.append("Rows: previous, columns: next. "
                   f"Off-diagonal spread: {off_diagonal_spread(co)}.")
        out.append("")
        out.extend(_md_table(co.reset_index(), [str(c) for c in co.columns], lead=["previous"]))
        out.append("")
    return "\n".join(out)


def _md_table(frame: pd.DataFrame, value_columns: list[str], *, lead: list[str]) -> list[str]:
    frame = frame.copy()
    frame.columns = [str(c) for c in frame.columns]
    header = lead + value_columns
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for _, row in frame.iterrows():
        lines.append("| " + " | ".join(str(row[c]) for c in header) + " |")
    return lines
