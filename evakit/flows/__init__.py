"""The stage chains as plain functions: each stage's file wrapper and the whole study flow.

A flow calls the library of each stage in order and passes objects between them (a
``GaitLibrary``, a GEA table, a ``Study``); it never builds argument lists for the command line.
The commands of :mod:`evakit._cli` are thin wrappers over these functions.

- :mod:`evakit.flows.validate`: ``validate_study`` (``evakit validate``).
- :mod:`evakit.flows.pep`: ``synthetic_model``, the PEP model of the default synthetic study.
"""
