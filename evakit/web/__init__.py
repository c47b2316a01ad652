"""The live EVA system: a real-time engine server and a WebGL/WebXR trial viewer.

``evakit serve`` runs :func:`evakit.web.app.create_app` on uvicorn. A trial page opens a
WebSocket; the server builds the trial with :func:`evakit.sim.trial.prepare_trial` (the code of
``evakit simulate trial``) and steps it in real time with the participant's streamed head pose as
the gaze target and a moving RVO2 obstacle (:mod:`evakit.web.live`). The browser only draws
(:mod:`evakit.web.static`): the gaze equations run once, in :mod:`evakit.sim.gaze`.

Only :mod:`evakit.web.app`, :mod:`evakit.web.auth`, :mod:`evakit.web.routes` and
:mod:`evakit.web.serve` import the web framework; the protocol, the live engine loop and the
scene export are plain Python.
"""
