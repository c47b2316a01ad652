"""Statistics of evakit: Friedman, Wilcoxon signed-rank, corrections, effect sizes,
descriptives, the identification task and their vectorised forms for power analysis.

For notebooks, pingouin's style (a long DataFrame and column names, one row per test back):

* :func:`friedman` (``data, dv=, within=, subject=, by=``): ``friedman.csv``'s columns;
* :func:`wilcoxon`: one paired Wilcoxon signed-rank test per cell;
* :func:`posthoc`: every pair of levels, corrected per cell: ``wilcoxon.csv``'s columns.

On arrays: :func:`friedman_matrix` (participants x conditions) and
:func:`wilcoxon_signed_rank` (paired samples). The whole questionnaire analysis of a report is
:func:`evakit.stats.analysis.analyze_responses`. Importing this package loads numpy only
(SciPy and pandas are imported by the functions that need them).
"""

from evakit.stats._frames import friedman, posthoc, wilcoxon
from evakit.stats._friedman import FriedmanResult, friedman_matrix
from evakit.stats._wilcoxon import WilcoxonResult, wilcoxon_signed_rank

__all__ = [
    "FriedmanResult",
    "WilcoxonResult",
    "friedman",
    "friedman_matrix",
    "posthoc",
    "wilcoxon",
    "wilcoxon_signed_rank",
]
