"""simulate_trial and trial manifests: contents per condition, determinism, round trip, errors."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from evakit.errors import EvakitError, SimulationError
from evakit.gait.library import GaitLibrary, load_library, read_index
from evakit.gait.skeleton import ROOT
from evakit.gea.association import read_gea
from evakit.sim.trial import (
    MANIFEST_KEYS,
    default_seed,
    load_trial,
    simulate_trial,
    simulate_trial_files,
    trial_path,
)


def sim(study, library, scenario="garden", condition="eva-g", **kw):
    lib, gea = library
    kw.setdefault("duration_s", 4.0)
    return simulate_trial_files(study, scenario, condition, library_dir=lib, gea_path=gea, **kw)


def test_objects_in_memory_give_the_same_trial_as_the_files(eva_study, library, tmp_path):
    # a notebook passes the gaits it just made and the GEA table it just labelled; the trial
    # is byte-for-byte the one the files give
    lib, gea = library
    in_memory = GaitLibrary.from_gaits(load_library(lib))
    pd.testing.assert_frame_equal(in_memory.index, read_index(lib))
    table = read_gea(gea)
    a = simulate_trial(eva_study, "crossing", "eva-g", library=in_memory, gea=table,
                       duration_s=2.0)
    b = sim(eva_study, library, "crossing", "eva-g", duration_s=2.0)
    a.save(tmp_path / "a.npz")
    b.save(tmp_path / "b.npz")
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_manifest_layout(eva_study, library, tmp_path):
    t = sim(eva_study, library, "crossing", "eva-g")
    n, frames = 8, 120
    assert (t.num_agents, t.num_frames, t.fps, t.duration_s) == (n, frames, 30.0, 4.0)
    a = t.arrays()
    assert tuple(a) == MANIFEST_KEYS
    assert a["root_xz"].shape == (frames, n, 2) and a["root_xz"].dtype == np.float32
    assert a["joints"].shape == (frames, n, 16, 3) and a["joints"].dtype == np.float32
    for k in ("heading", "neck_flexion_deg", "neck_rotation_deg"):
        assert a[k].shape == (frames, n) and a[k].dtype == np.float32
    assert a["agent"].tolist() == [f"id{i:02d}" for i in range(1, 9)]
    assert set(a["emotion"]) <= {"happy", "angry", "sad", "neutral"}
    assert set(a["gender"]) == {"male", "female"}
    meta = json.loads(str(a["meta"]))
    assert meta["scenario"] == "crossing" and meta["condition"] == "eva-g"
    assert meta["participant_position"] == [6.8, 6.8] and meta["participant_eye_height"] == 1.65
    assert meta["participant_look_at"] == [-4.0, -4.0] and meta["study"] == "eva2019"
    assert meta["participant"] == "" and meta["seed"] == default_seed(eva_study, "crossing")
    # joints sit on the agents: root joint within the gait's sway of root_xz
    off = t.joints[:, :, ROOT, [0, 2]] - t.root_xz
    assert np.abs(off).max() < 0.1
    # heading follows the walking direction (yaw 0 = +Z, positive towards +X)
    v = np.diff(t.root_xz, axis=0)
    fast = np.linalg.norm(v, axis=-1) > 0.03
    yaw = np.arctan2(v[..., 0], v[..., 1])
    err = np.angle(np.exp(1j * (yaw - t.heading[1:])))[fast]
    assert np.median(np.abs(err)) < 0.05


def test_same_seed_same_bytes_other_seed_other_bytes(eva_study, library, tmp_path):
    paths = [
        sim(eva_study, library, seed=s).save(tmp_path / f"{i}.npz") for i, s in enumerate((5, 5, 6))
    ]
    a, b, c = (p.read_bytes() for p in paths)
    assert a == b and a != c
    # saving the same trial twice gives the same bytes too (fixed zip timestamps)
    t = load_trial(paths[0])
    assert t.save(tmp_path / "again.npz").read_bytes() == a


def test_round_trip(eva_study, library, tmp_path):
    t = sim(eva_study, library, "scifi", "eva-o")
    back = load_trial(t.save(tmp_path / "sub" / "t.npz"))
    for k, v in t.arrays().items():
        assert np.array_equal(back.arrays()[k], v), k
    assert back.meta == t.meta


def test_baseline_is_one_neutral_gait_without_gaze(eva_study, library):
    lib, gea = library
    t = sim(eva_study, library, "parking", "baseline")
    assert set(t.emotion) == {"neutral"} and len(set(t.gait_id)) == 1
    labels = pd.read_csv(gea).set_index("gait_id")["label"]
    assert labels[t.gait_id[0]] == "neutral"
    assert np.all(t.neck_rotation_deg == 0)
    # flexion is the gait's own (the synthetic neutral gaits lean the head 6 deg)
    assert t.neck_flexion_deg == pytest.approx(6.0, abs=0.5)


def test_eva_o_and_eva_g_share_agents_and_differ_in_gaze(eva_study, library):
    # seed 1 draws one agent of each emotion in the garden
    o = sim(eva_study, library, "garden", "eva-o", duration_s=8.0, seed=1)
    g = sim(eva_study, library, "garden", "eva-g", duration_s=8.0, seed=1)
    assert sorted(g.emotion) == ["angry", "happy", "neutral", "sad"]
    assert o.emotion.tolist() == g.emotion.tolist() and o.gait_id.tolist() == g.gait_id.tolist()
    assert np.array_equal(o.root_xz, g.root_xz)  # gaze does not change navigation
    assert np.all(o.neck_rotation_deg == 0)
    # in EVA-G every agent whose emotion gazes does so within 10 m of the participant
    (px, pz), ph = g.meta["participant_position"], g.meta["participant_eye_height"]
    eye = np.array([px, ph, pz])
    head = g.joints[:, :, 3]
    dist = np.hypot(head[..., 0] - eye[0], head[..., 2] - eye[2])
    checked = 0
    for k, e in enumerate(g.emotion):
        near = dist[:, k] < 9.0
        settled = near & np.roll(near, 30, axis=0)  # near for the last second
        settled[:30] = False
        if not settled.any():
            continue
        checked += 1
        if e == "sad":
            assert g.neck_flexion_deg[settled, k] == pytest.approx(10.0, abs=1e-3)
            assert np.all(g.neck_rotation_deg[:, k] == 0)
        elif e == "happy":
            assert g.neck_flexion_deg[settled, k] == pytest.approx(-5.0, abs=1e-3)
        if e in ("happy", "angry"):  # eqs. 7, 9: rotation towards the participant
            toward = np.arctan2(eye[0] - head[:, k, 0], eye[2] - head[:, k, 2]) - g.heading[:, k]
            toward = np.degrees(np.angle(np.exp(1j * toward)))
            ok = settled & (np.abs(toward) < 170)  # clamped to the neck's 70 deg
            err = np.abs(np.clip(toward[ok], -70, 70) - g.neck_rotation_deg[ok, k])
            assert ok.sum() > 10 and np.median(err) < 2.0
        if e == "angry":  # eq. 8 (atan2 form): elevation of the line of sight
            elev = np.degrees(np.arctan2(head[:, k, 1] - eye[1], dist[:, k]))
            assert np.median(np.abs(elev[settled] - g.neck_flexion_deg[settled, k])) < 1.0
        elif e == "neutral":
            assert np.all(g.neck_rotation_deg[:, k] == 0)
            assert np.array_equal(g.joints[:, k], o.joints[:, k])
    assert checked >= 3, g.emotion


def test_emotional_gaits_come_from_gea_and_match_gender(eva_study, library):
    lib, gea = library
    labels = pd.read_csv(gea).set_index("gait_id")["label"]
    genders = read_index(lib).set_index("gait_id")["gender"]
    seen = set()
    for seed in range(4):
        t = sim(eva_study, library, "crossing", "eva-o", seed=seed, duration_s=0.2)
        for e, gd, gid in zip(t.emotion, t.gender, t.gait_id, strict=True):
            assert labels[gid] == e and genders[gid] == gd
        assert len(set(t.gait_id)) >= min(8, len(t.gait_id)) - 3  # few repeats
        assert t.meta["gender_mismatch"] == []
        seen |= set(t.emotion)
    assert seen == {"happy", "angry", "sad", "neutral"}


def test_nearest_speed_selection(eva_study, library):
    study = eva_study.model_copy(
        update={
            "gaits": eva_study.gaits.model_copy(
                update={"selection": "nearest_speed", "preferred_speed_mps": 1.33}
            )
        }
    )
    t = sim(study, library, "garden", "baseline", duration_s=0.2)
    assert set(t.gait_id) == {"t12"}  # neutral gaits at 1.20, 1.30, 1.35 m/s: 1.35 is nearest


def test_participant_changes_the_default_seed(eva_study, library):
    a = sim(eva_study, library, duration_s=0.2)
    b = sim(eva_study, library, duration_s=0.2, participant="P03")
    assert b.meta["participant"] == "P03" and b.meta["seed"] != a.meta["seed"]


def test_errors(eva_study, library, tmp_path):
    lib, gea = library
    with pytest.raises(SimulationError, match="unknown scenario 'nowhere'.*crossing"):
        sim(eva_study, library, "nowhere")
    with pytest.raises(SimulationError, match="unknown condition 'eva-x'"):
        sim(eva_study, library, "garden", "eva-x")
    with pytest.raises(EvakitError, match="no such gea file") as err:
        simulate_trial_files(eva_study, "garden", "eva-g", library_dir=lib,
                             gea_path=tmp_path / "x.csv")
    assert err.value.exit_code == 2
    with pytest.raises(EvakitError, match="not a gait library"):
        simulate_trial_files(eva_study, "garden", "eva-g", library_dir=tmp_path, gea_path=gea)
    frame = pd.read_csv(gea)
    frame.loc[0, "gait_id"] = "ghost"
    frame.to_csv(tmp_path / "ghost.csv", index=False)
    with pytest.raises(SimulationError, match="ghost.*not in the gait library"):
        simulate_trial_files(
            eva_study, "garden", "eva-g", library_dir=lib, gea_path=tmp_path / "ghost.csv"
        )
    frame = pd.read_csv(gea)
    frame.loc[frame["label"] == "sad", "label"] = np.nan
    frame.to_csv(tmp_path / "nosad.csv", index=False)
    with pytest.raises(SimulationError, match=r"GEA\(sad\) is empty"):
        for seed in range(20):  # some seed draws a sad agent
            simulate_trial_files(
                eva_study,
                "crossing",
                "eva-o",
                library_dir=lib,
                seed=seed,
                gea_path=tmp_path / "nosad.csv",
                duration_s=0.1,
            )
    with pytest.raises(SimulationError, match="duration"):
        sim(eva_study, library, duration_s=-1.0)


def test_load_trial_errors(eva_study, library, tmp_path):
    with pytest.raises(SimulationError, match="no such trial manifest"):
        load_trial(tmp_path / "none.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(SimulationError, match="not a readable"):
        load_trial(tmp_path / "junk.npz")
    good = sim(eva_study, library, duration_s=0.2).save(tmp_path / "good.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(good[: len(good) // 2])
    with pytest.raises(SimulationError, match="not a readable"):
        load_trial(tmp_path / "cut.npz")
    a = sim(eva_study, library, duration_s=0.2).arrays()
    np.savez(tmp_path / "short.npz", **{k: v for k, v in a.items() if k != "joints"})
    with pytest.raises(SimulationError, match="missing joints"):
        load_trial(tmp_path / "short.npz")
    a["heading"] = a["heading"][:-1]
    np.savez(tmp_path / "bad.npz", **a)
    with pytest.raises(SimulationError, match="heading must have shape"):
        load_trial(tmp_path / "bad.npz")


def test_trial_path(tmp_path):
    assert trial_path(tmp_path, "garden", "eva-g") == tmp_path / "trials" / "garden__eva-g.npz"
    assert trial_path(tmp_path, "garden", "eva-g", "P01").name == "garden__eva-g__P01.npz"


@pytest.mark.parametrize("scenario", ["crossing", "garden", "parking", "scifi"])
def test_study_scenarios_walk_clear_and_in_view(eva_study, library, scenario):
    from scipy.spatial.distance import pdist

    from evakit.config import load_layout
    from evakit.sim.scenario import distance_to_obstacles, navigation_polygons

    t = sim(eva_study, library, scenario, "eva-g", duration_s=15.0)
    layout = load_layout(eva_study.layout_path(scenario))
    r = t.agent_radius
    closest = min(pdist(frame).min() for frame in t.root_xz.astype(np.float64))
    assert closest >= 2 * r - 0.02
    clear = distance_to_obstacles(t.root_xz.reshape(-1, 2), navigation_polygons(layout))
    assert clear.min() >= r - 0.01
    # agents keep walking (most of the time at their gait's speed) and are mostly in front of
    # the participant (within 60 deg and 25 m of the initial view direction)
    walked = np.linalg.norm(np.diff(t.root_xz, axis=0), axis=-1).sum(axis=0)
    assert np.all(walked > 0.7 * np.array(t.meta["gait_speed_mps"]) * t.duration_s)
    assert sum(t.meta["targets_reached"]) >= t.num_agents
    pv = np.array(layout.participant.position)
    look = np.array(layout.participant.look_at) - pv
    d = t.root_xz - pv
    dist = np.linalg.norm(d, axis=-1)
    cos = (d @ (look / np.linalg.norm(look))) / np.maximum(dist, 1e-9)
    assert np.mean((cos > np.cos(np.radians(60))) & (dist < 25)) > 0.5


def test_emotions_are_stratified_and_seeded(eva_study, library):
    from collections import Counter

    from evakit.sim.gaits import assign_gaits, read_gea_table

    lib, gea = library
    index, table = read_index(lib), read_gea_table(gea)

    def draw(n, seed, emotional=True):
        return assign_gaits(
            eva_study,
            emotional=emotional,
            n_agents=n,
            index=index,
            gea=table,
            rng=np.random.default_rng(seed),
        )

    for seed in range(5):
        assert Counter(draw(8, seed).emotion) == {e: 2 for e in eva_study.emotions}
        assert sorted(draw(4, seed).emotion) == sorted(eva_study.emotions)
        counts = Counter(draw(6, seed).emotion)
        assert sorted(counts.values()) == [1, 1, 2, 2]
    assert draw(8, 1) == draw(8, 1) and draw(8, 1).emotion != draw(8, 2).emotion
    first = [draw(1, s).emotion[0] for s in range(400)]  # each agent's emotion is uniform
    assert all(abs(first.count(e) / 400 - 0.25) < 0.07 for e in eva_study.emotions)
    base = draw(8, 0, emotional=False)
    assert set(base.emotion) == {"neutral"} and len(set(base.gait_id)) == 1
    assert base.gender == ["male", "female"] * 4 or base.gender == ["female", "male"] * 4
