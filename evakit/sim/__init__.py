"""Crowd simulation (the paper's Section 4): layouts, RVO2 navigation, gait playback, gaze.

Modules: :mod:`~evakit.sim.rvo` (checked pyrvo wrapper), :mod:`~evakit.sim.scenario` (layout
geometry, spawn sampling), :mod:`~evakit.sim.crowd` (steering policy), :mod:`~evakit.sim.gaits`
(emotion, gender and gait per agent), :mod:`~evakit.sim.playback` (gait loops by distance
walked), :mod:`~evakit.sim.gaze` (eqs. 6-11), :mod:`~evakit.sim.engine` (one step of it all),
:mod:`~evakit.sim.trial` (manifests), :mod:`~evakit.sim.bench` (``evakit bench sim``).
"""
