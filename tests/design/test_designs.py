"""Counterbalancing designs.

Reference Williams squares: Williams (1949), "Experimental designs balanced for the
estimation of residual effects of treatments", Aust. J. Sci. Res. A 2, 149-168; for four
treatments the square ABDC/BCAD/CDBA/DACB, for three the pair of squares ABC/BCA/CAB and
CBA/ACB/BAC (as tabulated e.g. in Jones & Kenward, Design and Analysis of Cross-Over Trials).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from evakit.design import designs
from evakit.errors import ScheduleError


def _letters(seqs):
    return ["".join("ABCDEFGH"[i] for i in s) for s in seqs]


def test_williams_four_matches_reference():
    assert _letters(designs.williams(4)) == ["ABDC", "BCAD", "CDBA", "DACB"]


def test_williams_three_matches_reference():
    assert sorted(_letters(designs.williams(3))) == sorted(
        ["ABC", "BCA", "CAB", "CBA", "ACB", "BAC"]
    )
    assert len(designs.williams(3)) == 6


@pytest.mark.parametrize("n", range(2, 9))
def test_williams_balances_positions_and_carryover(n):
    seqs = designs.williams(n)
    assert len(seqs) == (n if n % 2 == 0 else 2 * n)
    arr = np.array(seqs)
    for pos in range(n):  # every treatment equally often at every position
        counts = np.bincount(arr[:, pos], minlength=n)
        assert counts.min() == counts.max()
    carry = designs.carryover_counts(seqs, n)
    off = carry[~np.eye(n, dtype=bool)]
    assert off.min() == off.max() == (1 if n % 2 == 0 else 2)
    assert np.all(np.diag(carry) == 0)


def test_latin_is_cyclic():
    assert designs.latin(3) == [(0, 1, 2), (1, 2, 0), (2, 0, 1)]


def test_full_is_all_permutations():
    assert designs.full(3) == list(itertools.permutations(range(3)))
    with pytest.raises(ScheduleError, match="40320|362880"):
        designs.full(9)


def test_fixed_and_random():
    assert designs.fixed(3) == [(0, 1, 2)]
    assert designs.sequences("random", 3) is None
    rng = np.random.default_rng(1)
    seqs = designs.random_sequences(4, 50, rng)
    assert all(sorted(s) == [0, 1, 2, 3] for s in seqs)
    assert len(set(seqs)) > 5


def test_unknown_design_is_refused():
    with pytest.raises(ScheduleError, match="unknown counterbalancing design 'wiliams'"):
        designs.sequences("wiliams", 3)
