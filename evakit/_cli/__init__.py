"""The command line of evakit (private): every click command, the shared options and the root
group with its lazy registry.

Library packages never import click; they return data and raise :class:`evakit.errors.
EvakitError`. The modules here parse options, call the library (through :mod:`evakit.flows`
for the chains of stages), write files and print a short summary. Module by module:

- :mod:`evakit._cli.root`: ``LazyGroup``, ``RootGroup``, the registry, ``cli`` and ``main``.
- :mod:`evakit._cli.options`: the options many commands share (``seed_option``,
  ``experiment_dir_option``, output options).
- :mod:`evakit._cli.errors`: turning ``OSError`` into a clean evakit error.
- one module per stage: ``config``, ``design``, ``gait``, ``gait_synth``, ``gea``, ``sim``,
  ``render``, ``participants``, ``store``, ``report``, ``power``, ``demo``.
"""
