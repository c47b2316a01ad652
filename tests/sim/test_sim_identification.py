"""The emotion identification agents: plan, single-agent EVA-G trials, gaze, determinism, errors."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from evakit.errors import SimulationError
from evakit.gait.library import GaitLibrary, read_index
from evakit.sim.gaits import assign_gaits, read_gea_table
from evakit.sim.identification_agents import (
    SPAWN_RANGE_FRACTION,
    identification_path,
    identification_seed,
    simulate_identification_agents,
)
from evakit.sim.trial import load_trial

TINY = {"duration_s": 0.5, "fps": 5.0}


def _objects(lib, gea):
    """The library and GEA table as the simulator takes them."""
    return {"library": GaitLibrary.load(lib), "gea": read_gea_table(gea)}


@pytest.fixture(scope="module")
def trials(eva_study, library):
    lib, gea = library
    return simulate_identification_agents(eva_study, **_objects(lib, gea), **TINY)


def test_eight_lone_agents_with_the_planned_emotions_and_genders(eva_study, library, trials):
    from evakit.design.schedule import build_schedule

    # the plan each participant sees (identification.csv), here participant 1's agents
    ident = build_schedule(eva_study, participants=2).identification
    plan = ident[ident.participant == ident.participant.iloc[0]].sort_values("agent")
    assert len(trials) == 8 and plan.agent.tolist() == [f"id{i:02d}" for i in range(1, 9)]
    got = [(t.agent[0], t.emotion[0], t.gender[0]) for t in trials]
    assert got == list(zip(plan.agent, plan.emotion, plan.gender, strict=True))
    # Section 5.2: two agents per emotion, one male and one female
    assert got[:2] == [("id01", "happy", "male"), ("id02", "happy", "female")]
    assert sorted(e for _, e, _ in got) == sorted(["happy", "angry", "sad", "neutral"] * 2)
    lib, gea_path = library
    labels = pd.read_csv(gea_path).set_index("gait_id")["label"]
    genders = read_index(lib).set_index("gait_id")["gender"]
    for t in trials:
        assert (t.num_agents, t.num_frames, t.fps) == (1, 2, 5.0)  # alone; 0.5 s at 5 fps
        g = t.gait_id[0]
        assert labels[g] == t.emotion[0], "gait drawn from GEA(emotion)"
        assert genders[g] == t.gender[0], "gait of the agent's gender (the library has both)"
        m = t.meta
        assert m["scenario"] == "garden"  # identification.scenario in configs/eva2019.yaml
        assert m["condition"] == f"identification:{t.emotion[0]}"
        assert m["eva_condition"] == "eva-g" and m["gaze"] and m["emotional_gaits"]
        assert m["identification_agent"] == t.agent[0] and m["gender_mismatch"] == []
        assert m["seed"] == identification_seed(eva_study, t.agent[0])


def test_gaze_is_active_for_happy_angry_sad_and_not_for_neutral(eva_study, trials):
    gz = eva_study.gaze
    eye = np.array(trials[0].meta["participant_position"])
    for t in trials:
        e = t.emotion[0]
        # starts within gaze range of the participant
        assert np.linalg.norm(t.root_xz[0, 0] - eye) <= SPAWN_RANGE_FRACTION * gz.max_distance_m
        flex, rot = t.neck_flexion_deg[:, 0], t.neck_rotation_deg[:, 0]
        if e == "happy":  # eq. 6: fixed -5 deg head-up, eq. 7: turns towards the participant
            np.testing.assert_allclose(flex, gz.happy_flexion_deg, atol=1e-4)
            assert np.abs(rot).max() > 5.0
        elif e == "angry":  # eqs. 8-9: looks at the participant's eyes
            assert np.abs(rot).max() > 5.0
        elif e == "sad":  # eqs. 10-11: +10 deg head-down, no rotation
            np.testing.assert_allclose(flex, gz.sad_flexion_deg, atol=1e-4)
            np.testing.assert_array_equal(rot, 0.0)
        else:  # neutral keeps the gait's own head (conftest gaits: 6 deg pitch)
            np.testing.assert_array_equal(rot, 0.0)
            np.testing.assert_allclose(flex, 6.0, atol=0.5)


def test_deterministic_bytes_and_seed_changes_them(eva_study, library, trials, tmp_path):
    lib, gea = library
    again = simulate_identification_agents(eva_study, **_objects(lib, gea), **TINY)
    other = simulate_identification_agents(eva_study, **_objects(lib, gea), seed=99,
                                           **TINY)
    for a, b, c in zip(trials, again, other, strict=True):
        pa = a.save(identification_path(tmp_path / "a", a.agent[0]))
        pb = b.save(identification_path(tmp_path / "b", b.agent[0]))
        pc = c.save(identification_path(tmp_path / "c", c.agent[0]))
        assert pa.name == f"identification__{a.agent[0]}.npz"
        assert pa.read_bytes() == pb.read_bytes() != pc.read_bytes()
        assert load_trial(pa).meta == a.meta
    # the default base seed is the study's
    assert trials[0].meta["seed"] == identification_seed(eva_study, "id01", eva_study.seed)
    assert len({t.meta["seed"] for t in trials}) == 8


def test_bad_study_settings_are_named(eva_study, library):
    lib, gea = library
    bad = eva_study.model_copy(update={
        "identification": eva_study.identification.model_copy(update={"scenario": "nowhere"})})
    with pytest.raises(SimulationError, match="identification.scenario.*nowhere") as e:
        simulate_identification_agents(bad, **_objects(lib, gea), **TINY)
    assert e.value.bad_input
    no_gaze = eva_study.model_copy(update={
        "conditions": [c for c in eva_study.conditions if not c.gaze]})
    with pytest.raises(SimulationError, match="emotional_gaits: true and gaze: true"):
        simulate_identification_agents(no_gaze, **_objects(lib, gea), **TINY)


def test_forced_emotions_and_genders_are_checked(eva_study, library):
    lib, gea_path = library
    index, gea = read_index(lib), read_gea_table(gea_path)

    def assign(**kw):
        kw.setdefault("emotional", True)
        return assign_gaits(eva_study, n_agents=2, index=index, gea=gea,
                            rng=np.random.default_rng(0), **kw)

    a = assign(emotions=["sad", "angry"], genders=["female", "male"])
    assert (a.emotion, a.gender) == (["sad", "angry"], ["female", "male"])
    # conftest library: sad t07 m, t08 f, t09 m; angry t04 m, t05 f, t06 m
    assert a.gait_id[0] == "t08" and a.gait_id[1] in {"t04", "t06"}
    with pytest.raises(SimulationError, match="2 agent"):
        assign(emotions=["sad"])
    with pytest.raises(SimulationError, match="unknown emotion.*bored"):
        assign(emotions=["sad", "bored"])
    with pytest.raises(SimulationError, match="emotional_gaits"):
        assign(emotional=False, emotions=["sad", "sad"])
