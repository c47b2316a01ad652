"""The layouts give the gaze model a chance (the thresholds of docs/simulation.md), and
eqs. 10-11 (sad flexion) apply whatever the participant's distance."""

from __future__ import annotations

import numpy as np
import pytest

from evakit.sim.survey import (
    Thresholds,
    format_summary,
    summarise_survey,
    survey_failures,
    survey_scenarios,
)
from evakit.sim.trial import simulate_trial_files


def test_every_scenario_gives_gaze_opportunities(eva_study, library):
    # A few seeds of shorter, coarser trials (the docs table: seeds 1..20, 30 s at 30 fps).
    lib, gea = library
    rows = survey_scenarios(
        eva_study, library_dir=lib, gea_path=gea, seeds=(1, 2), duration_s=12.0, fps=10.0
    )
    summary = summarise_survey(rows)
    assert [s["scenario"] for s in summary] == list(eva_study.scenario_ids)
    assert survey_failures(summary) == [], format_summary(summary)
    for s in summary:
        # nobody walks into the participant (0.4 m obstacle + 0.3 m agent radius) ...
        assert s["closest_to_participant_m_min"] >= 1.5
        # ... RVO2 keeps agents apart (two radii, up to its small slack) ...
        assert s["closest_between_agents_m_min"] >= 0.55
        # ... and they stay on the walkable surfaces (sidewalks and crossings in crossing)
        assert s["walkable_share_min"] >= 0.98


def test_survey_failures_names_what_is_missed():
    summary = [
        {
            "scenario": "x",
            "opportunity_share_median": 0.3,
            "on_share_gaze_median": 0.95,
            "gap_median": 0.5,
        }
    ]
    out = survey_failures(summary, Thresholds())
    assert out == [
        "x: median opportunity share 30.0% < 40%",
        "x: median gaze minus no-gaze on-participant share 50.0% < 60%",
    ]


FAR_LAYOUT = """
id: far
extent: {x: [-30, 30], z: [-30, 30]}
participant: {position: [0.0, -25.0], eye_height: 1.65, look_at: [0.0, 0.0]}
spawn: [{x: [-3, 3], z: [-3, 3]}]
routes: [[[-4, -4], [4, -4], [4, 4], [-4, 4]]]
duration_s: 4
"""


def test_sad_flexion_at_20_m_in_eva_g_not_in_eva_o(eva_study, library, tmp_path):
    # two sad agents walking a loop 21-29 m from the participant (beyond the 10 m gaze distance)
    lib, gea = library
    (tmp_path / "far.yaml").write_text(FAR_LAYOUT)
    scen = eva_study.scenarios[0].model_copy(update={"layout": str(tmp_path / "far.yaml")})
    study = eva_study.model_copy(update={"scenarios": (scen, *eva_study.scenarios[1:])})
    trials = {
        c: simulate_trial_files(
            study, scen.id, c, library_dir=lib, gea_path=gea, emotions=["sad", "sad"], seed=3
        )
        for c in ("eva-o", "eva-g")
    }
    g, o = trials["eva-g"], trials["eva-o"]
    dist = np.hypot(g.root_xz[..., 0] - 0.0, g.root_xz[..., 1] + 25.0)
    assert dist.min() > 20.0
    # EVA-G: theta_sad = 10 deg (after the first frame of the rate limit), no rotation (eq. 11)
    assert g.neck_flexion_deg[2:] == pytest.approx(10.0, abs=1e-3)
    assert np.all(g.neck_rotation_deg == 0)
    # EVA-O: the sad gaits' own head (20 deg of pitch in the test library), not 10
    assert np.abs(o.neck_flexion_deg - 10.0).min() > 5.0
