"""Reports: paper-layout tables, figures, report.md and report.html.

Used by ``evakit analyze`` (long-format files) and ``evakit report`` (a study database).
"""
