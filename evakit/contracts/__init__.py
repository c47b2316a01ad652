"""Shared contracts of evakit: the one definition of each thing several stages agree on.

Each module owns one contract and imports nothing of evakit but :mod:`evakit.errors` (a test
checks it), so any layer may use it:

- :mod:`evakit.contracts.answers`: answer files: the long columns of each kind, the blank
  tokens, and the one strict reader of every layout (long, wide, Qualtrics, XLSX).
- :mod:`evakit.contracts.csv_out`: the one writer of every CSV evakit writes
  (spreadsheet-safe cells).
- :mod:`evakit.contracts.emotions`: the emotion ids, their order and display names.
- :mod:`evakit.contracts.layout`: :class:`~evakit.contracts.layout.ExperimentDir`, the named
  paths of an experiment directory, the gait library's files and the default report folder.
- :mod:`evakit.contracts.provenance`: the ``<file>.provenance.json`` sidecar (one writer, one
  reader).
- :mod:`evakit.contracts.safe_yaml`: strict YAML reading (bounded alias expansion, no
  duplicate keys, UTF-8 with a line number).
- :mod:`evakit.contracts.tables`: the one strict table reader (CSV and XLSX cells with their
  lines; data tables with checked number columns), that answers and data tables go through.
- :mod:`evakit.contracts.text`: UTF-8 decoding of every text file read strictly (the line of
  a bad byte).
- :mod:`evakit.contracts.shared_data`: where the shared data folder (the paper's tables, the
  acted mocap walks) is: ``$EVAKIT_SHARED_DATA``, else a checkout's ``../shared/data``.

Import the modules directly (``from evakit.contracts.layout import ExperimentDir``); this
package re-exports nothing, so new contract modules can be added beside these.
"""
