"""The emotions of the EVA study: ids in canonical order and their display names.

The order is the order of every table, figure and tie-break (happy, angry, sad, neutral: the
paper's Table 1 and Fig. 4). A study config may list its own ``emotions``; this is the default
and the set every gait, rating and classifier column is checked against.
"""

from __future__ import annotations

EMOTIONS: tuple[str, ...] = ("happy", "angry", "sad", "neutral")
"""Emotion ids in canonical order (the order of every table and of tie-breaking)."""

DISPLAY_NAMES: dict[str, str] = {e: e.capitalize() for e in EMOTIONS}
"""Emotion id -> the name shown in tables and figures (``"happy"`` -> ``"Happy"``)."""


def display_name(emotion: str) -> str:
    """The display name of an emotion id (an id evakit does not know is capitalised)."""
    return DISPLAY_NAMES.get(emotion, emotion.capitalize())
