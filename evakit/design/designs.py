"""Order designs for within-subject factors.

Each design turns ``n`` treatments into a list of *sequences* (orders of ``0..n-1``).
Participants are later assigned to sequences in turn, so every sequence is used equally
often when the participant count is a multiple of the number of sequences.

- ``williams``: Williams (1949) design, balanced for first-order carryover: every
  treatment follows every other treatment equally often. ``n`` sequences for even ``n``,
  ``2n`` (the square and its mirror image) for odd ``n``.
- ``latin``: the cyclic Latin square (row ``i`` is ``i, i+1, ...`` mod ``n``); every
  treatment appears once at each position, but carryover is not balanced.
- ``full``: all ``n!`` permutations in lexicographic order.
- ``fixed``: the config order only.
- ``random``: no fixed sequences; each participant gets a seeded shuffle
  (see :func:`random_sequences`).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from evakit.errors import ScheduleError

DESIGNS = ("williams", "latin", "full", "random", "fixed")


def williams(n: int) -> list[tuple[int, ...]]:
    """Sequences of a Williams design for ``n`` treatments.

    The first sequence is ``0, 1, n-1, 2, n-2, ...``; sequence ``i`` adds ``i`` (mod ``n``)
    to every entry. For odd ``n`` the mirror images of these ``n`` sequences are appended,
    since one square cannot balance carryover then.

    Parameters
    ----------
    n : int
        Number of treatments (>= 1).

    Returns
    -------
    list of tuple of int
        ``n`` sequences for even ``n``, ``2n`` for odd ``n`` (``1`` for ``n == 1``).

    Examples
    --------
    >>> williams(4)
    [(0, 1, 3, 2), (1, 2, 0, 3), (2, 3, 1, 0), (3, 0, 2, 1)]
    """
    _check_n(n)
    if n == 1:
        return [(0,)]
    first = [0]
    low, high = 1, n - 1
    for k in range(1, n):
        if k % 2 == 1:
            first.append(low)
            low += 1
        else:
            first.append(high)
            high -= 1
    square = [tuple((v + i) % n for v in first) for i in range(n)]
    if n % 2 == 1:
        square += [tuple(reversed(row)) for row in square]
    return square


def latin(n: int) -> list[tuple[int, ...]]:
    """Sequences of the cyclic Latin square: row ``i`` is ``(i + j) mod n`` for ``j = 0..n-1``."""
    _check_n(n)
    return [tuple((i + j) % n for j in range(n)) for i in range(n)]


def full(n: int) -> list[tuple[int, ...]]:
    """All ``n!`` orders of ``n`` treatments, in lexicographic order (refused for ``n > 8``)."""
    _check_n(n)
    if n > 8:
        raise ScheduleError(
            f"the 'full' design for {n} treatments has {math.factorial(n)} sequences; "
            "choose williams, latin or random",
            bad_input=True,
        )
    return list(itertools.permutations(range(n)))


def fixed(n: int) -> list[tuple[int, ...]]:
    """The config order as the only sequence."""
    _check_n(n)
    return [tuple(range(n))]


def sequences(design: str, n: int) -> list[tuple[int, ...]] | None:
    """The sequences of a named design, or ``None`` for ``random`` (drawn per participant).

    Raises
    ------
    ScheduleError
        For an unknown design name.
    """
    builders = {"williams": williams, "latin": latin, "full": full, "fixed": fixed}
    if design == "random":
        return None
    if design not in builders:
        raise ScheduleError(
            f"unknown counterbalancing design '{design}'; expected one of {', '.join(DESIGNS)}",
            bad_input=True,
        )
    return builders[design](n)


def sequence_count(design: str, n: int) -> int:
    """How many distinct sequences a design cycles through (0 for ``random``)."""
    seqs = sequences(design, n)
    return 0 if seqs is None else len(seqs)


def random_sequences(n: int, count: int, rng: np.random.Generator) -> list[tuple[int, ...]]:
    """``count`` independent uniformly random orders of ``n`` treatments."""
    _check_n(n)
    return [tuple(int(v) for v in rng.permutation(n)) for _ in range(count)]


def carryover_counts(seqs: list[tuple[int, ...]], n: int) -> np.ndarray:
    """``counts[a, b]``: how often treatment ``b`` directly follows ``a`` over ``seqs``."""
    counts = np.zeros((n, n), dtype=int)
    for seq in seqs:
        for a, b in itertools.pairwise(seq):
            counts[a, b] += 1
    return counts


def _check_n(n: int) -> None:
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ScheduleError(f"a design needs at least one treatment, got {n!r}", bad_input=True)
