"""Headless rendering of trial stimuli and gait visualisations (pyrender, EGL or OSMesa).

Importing this package does not import pyrender; :func:`evakit.render.backend.import_pyrender`
selects the OpenGL platform first.
"""
