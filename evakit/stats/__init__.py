"""Statistics of evakit: Friedman, Wilcoxon signed-rank, corrections, effect sizes,
descriptives, the identification task and their vectorised forms for power analysis.

Modules are imported directly (``evakit.stats.analysis``, ``evakit.stats.wilcoxon``, ...);
this package imports nothing heavy.
"""
