"""One EVA step for a whole crowd: steering -> RVO2 -> heading -> gait poses -> gaze.

:class:`EvaEngine` ties the parts together; it is what :func:`evakit.sim.trial.simulate_trial`
records and what ``evakit bench sim`` times. Per step the only per-agent Python-level work is
the pyrvo calls (``set_agent_pref_velocity`` for agents whose preferred velocity changed, and
``get_agent_position`` for all); everything else is whole-crowd numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from evakit.sim.crowd import Steering
from evakit.sim.gaze import GazeController
from evakit.sim.playback import GaitPlayer, to_world
from evakit.sim.rvo import RVOCrowd

TURN_RATE = np.radians(360.0)
"""Fastest body turn (rad/s) when the walking direction changes."""

MIN_TURN_SPEED = 0.05
"""Below this speed (m/s) an agent keeps its heading (no turning on the spot from jitter)."""


@dataclass
class Frame:
    """State of the crowd after a step (arrays are owned by the caller)."""

    position: np.ndarray
    """float64[N, 2] ground position (x, z)."""
    heading: np.ndarray
    """float64[N] body yaw (rad)."""
    joints: np.ndarray
    """float32[N, 16, 3] world joint positions after gaze."""
    flexion: np.ndarray
    """float64[N] neck flexion (rad, positive = head down)."""
    rotation: np.ndarray
    """float64[N] neck rotation (rad, positive towards the agent's left)."""


class EvaEngine:
    """Steps a crowd and poses it.

    Parameters
    ----------
    crowd : RVOCrowd
        With obstacles and agents added.
    steering : Steering
        Targets and preferred speeds of the same agents.
    player : GaitPlayer
        Gait loops of the same agents.
    gaze : GazeController
        Neck angles (``enabled=False`` for conditions without gaze).
    participant_eye : array, shape (3,)
        The participant's eye (x, height, z).
    rng : numpy.random.Generator
        For the steering's random goal choices.
    pref_tolerance : float
        A preferred velocity is sent to RVO2 only when it changed by more than this (m/s)
        since it was last sent; 0 sends every agent every step.
    """

    def __init__(
        self,
        crowd: RVOCrowd,
        steering: Steering,
        player: GaitPlayer,
        gaze: GazeController,
        participant_eye,
        rng: np.random.Generator,
        *,
        pref_tolerance: float = 1e-3,
    ) -> None:
        n = crowd.num_agents
        if not (steering.num_agents == player.num_agents == gaze.codes.size == n):
            raise ValueError(
                f"crowd ({n}), steering ({steering.num_agents}), player ({player.num_agents}) "
                f"and gaze ({gaze.codes.size}) must hold the same agents"
            )
        self.crowd = crowd
        self.steering = steering
        self.player = player
        self.gaze = gaze
        self.participant_eye = np.asarray(participant_eye, dtype=np.float64)
        self.rng = rng
        self.pref_tolerance = float(pref_tolerance)
        self.dt = crowd.time_step
        self.position = crowd.positions()
        targets = steering.target_points() - self.position
        self.heading = np.arctan2(targets[:, 0], targets[:, 1])
        self._sent = np.full((n, 2), np.inf)
        self._ids = np.arange(n)
        self.pref_sent = 0
        """Preferred velocities sent to RVO2 so far (for benchmarks)."""

    @property
    def num_agents(self) -> int:
        """Number of agents."""
        return self.crowd.num_agents

    def navigate(self) -> np.ndarray:
        """Steering + RVO2 step + positions; returns the distance each agent moved."""
        pref = self.steering.update(self.position, self.dt, self.rng)
        if self.pref_tolerance > 0:
            changed = np.abs(pref - self._sent).max(axis=1) > self.pref_tolerance
            if changed.all():
                self.crowd.set_pref_velocities(pref)
                self._sent = pref
                self.pref_sent += len(pref)
            elif changed.any():
                ids = self._ids[changed]
                self.crowd.set_pref_velocities(pref[changed], ids)
                self._sent[changed] = pref[changed]
                self.pref_sent += len(ids)
        else:
            self.crowd.set_pref_velocities(pref)
            self.pref_sent += len(pref)
        self.crowd.step()
        new = self.crowd.positions()
        move = new - self.position
        self.position = new
        dist = np.hypot(move[:, 0], move[:, 1])
        moving = dist > MIN_TURN_SPEED * self.dt
        want = np.arctan2(move[:, 0], move[:, 1])
        turn = np.mod(want - self.heading + np.pi, 2 * np.pi) - np.pi
        lim = TURN_RATE * self.dt
        self.heading = np.where(moving, self.heading + np.clip(turn, -lim, lim), self.heading)
        self.heading = np.mod(self.heading + np.pi, 2 * np.pi) - np.pi
        return dist

    def pose(self, step_distance) -> tuple[np.ndarray, np.ndarray]:
        """Gait poses + gaze for the current positions; returns (world joints, local poses)."""
        local = self.player.advance(step_distance)
        self.gaze.update(local, self.heading, self.position, self.participant_eye, self.dt)
        return to_world(local, self.heading, self.position), local

    def step(self) -> Frame:
        """One full EVA step."""
        dist = self.navigate()
        joints, _ = self.pose(dist)
        return Frame(
            position=self.position,
            heading=self.heading,
            joints=joints,
            flexion=self.gaze.flexion,
            rotation=self.gaze.rotation.copy(),
        )
