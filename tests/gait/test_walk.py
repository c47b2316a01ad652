"""Walking speed along the ground track, rest-frame trimming, walk checks and batch import.

Reference values: the synthesiser's own walking speed (``meta["speed_mps"]``, the speed it
moves the body at along +Z); curved walks are that straight walk bent onto a path parametrised
by arc length (each joint's forward coordinate becomes arc length, its sideways coordinate an
offset along the path's normal), so the walking speed along the path is unchanged.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from evakit.errors import GaitError
from evakit.gait.bvh import import_bvh, import_bvh_files, write_bvh
from evakit.gait.library import Gait, read_index
from evakit.gait.skeleton import L_HAND, L_SHOULDER, R_HAND, R_SHOULDER, ROOT
from evakit.gait.speed import displacement_speed, forward_speed, path_speed
from evakit.gait.synth import synthesize_library
from evakit.gait.walk import check_walk, trim_rest


@pytest.fixture(scope="module")
def long_walk() -> Gait:
    """A straight synthetic walk of 12 strides at 30 fps."""
    return synthesize_library(1, seed=3, n_strides=12)[0]


def bend(gait: Gait, heading_of_s) -> np.ndarray:
    """Positions of ``gait`` bent onto the path whose heading (radians) at arc length s is
    ``heading_of_s(s)``."""
    p = np.asarray(gait.positions, dtype=np.float64)
    s_max = float(p[..., 2].max()) + 1.0
    s = np.linspace(0.0, s_max, 20001)
    theta = heading_of_s(s)
    ds = s[1] - s[0]
    x = np.concatenate([[0.0], np.cumsum(np.sin(theta[:-1]) * ds)])
    z = np.concatenate([[0.0], np.cumsum(np.cos(theta[:-1]) * ds)])
    fz = p[..., 2]
    th = np.interp(fz, s, theta)
    cx, cz = np.interp(fz, s, x), np.interp(fz, s, z)
    out = np.empty_like(p)
    # the walker's left (+X at heading 0) is the normal (cos th, -sin th)
    out[..., 0] = cx + p[..., 0] * np.cos(th)
    out[..., 2] = cz - p[..., 0] * np.sin(th)
    out[..., 1] = p[..., 1]
    return out


def test_straight_walk_speed_matches_the_synthesiser(long_walk):
    check = check_walk(long_walk.positions, long_walk.fps)
    assert check.regular, check.problems
    assert check.speed_mps == pytest.approx(long_walk.meta["speed_mps"], rel=0.02)
    assert check.displacement_speed_mps == pytest.approx(long_walk.meta["speed_mps"], rel=0.02)
    assert len(check.strides) >= 18
    assert np.std(check.stride_speeds_mps) < 0.03 * check.speed_mps


def test_figure_eight_gets_its_walking_speed(long_walk):
    v = long_walk.meta["speed_mps"]
    length = float(long_walk.positions[..., 2].max())
    radius = length / (4 * math.pi)  # two full circles, left then right: a figure-8

    def heading(s):
        return np.where(s < 2 * math.pi * radius, s / radius, 4 * math.pi - s / radius)

    p = bend(long_walk, heading)
    assert radius > 1.0
    check = check_walk(p, long_walk.fps)
    assert check.regular, check.problems
    assert check.speed_mps == pytest.approx(v, rel=0.04)
    # eq. 5's chord speed is far lower: the walker ends near where it started
    assert check.displacement_speed_mps < 0.5 * v


def test_walk_and_turn_back_gets_its_walking_speed(long_walk):
    v = long_walk.meta["speed_mps"]
    radius, straight = 0.8, 4.0

    def heading(s):
        return np.clip((s - straight) / radius, 0.0, math.pi)  # straight, U-turn, straight

    p = bend(long_walk, heading)
    check = check_walk(p, long_walk.fps)
    assert check.speed_mps == pytest.approx(v, rel=0.05)
    speed = forward_speed(p, long_walk.fps, window_s=long_walk.meta["cycle_s"])
    # through the turn itself (middle of the clip) the speed stays the walking speed
    assert path_speed(speed, 0, len(speed)) == pytest.approx(v, rel=0.06)
    assert displacement_speed(p, long_walk.fps, 0, len(p) - 1) < 0.8 * v


def test_sway_does_not_inflate_the_speed(long_walk):
    p = np.asarray(long_walk.positions, dtype=np.float64).copy()
    fps, cycle = long_walk.fps, long_walk.meta["cycle_s"]
    t = np.arange(p.shape[0]) / fps
    p[:, :, 0] += 0.08 * np.sin(2 * math.pi * t / cycle)[:, None]  # 8 cm side to side
    check = check_walk(p, fps)
    assert check.speed_mps == pytest.approx(long_walk.meta["speed_mps"], rel=0.02)


def with_tpose_and_rest(gait: Gait, rest_s: float = 1.0) -> np.ndarray:
    p = np.asarray(gait.positions, dtype=np.float64)
    rest = np.repeat(p[:1], int(rest_s * gait.fps), axis=0)
    tpose = p[:1].copy()
    for hand, shoulder, side in ((L_HAND, L_SHOULDER, 1), (R_HAND, R_SHOULDER, -1)):
        tpose[0, hand] = tpose[0, shoulder] + [side * 0.55, 0.0, 0.0]
    end = np.repeat(p[-1:], int(0.5 * gait.fps), axis=0)
    return np.concatenate([tpose, rest, p, end])


def test_tpose_and_rest_frames_are_trimmed(long_walk):
    fps = long_walk.fps
    p = with_tpose_and_rest(long_walk)
    trim = trim_rest(p, fps)
    assert trim.cut_start == "T-pose and rest" and trim.cut_end == "rest"
    # the T-pose frame and (most of) the second standing still; smoothing blurs the onset
    assert 1 + 0.7 * fps <= trim.start <= 1 + fps + 1
    assert len(p) - int(0.5 * fps) - 2 <= trim.stop <= len(p) - int(0.2 * fps)
    assert "T-pose and rest frame(s)" in trim.describe(len(p), fps)
    check = check_walk(p, fps)
    assert check.regular, check.problems
    assert check.speed_mps == pytest.approx(long_walk.meta["speed_mps"], rel=0.03)
    # untrimmed, the T-pose and standing frames spoil the measurement
    assert trim_rest(long_walk.positions, fps).start == 0


def test_irregular_and_non_walks_are_refused_with_a_reason(long_walk):
    fps = long_walk.fps
    p = np.asarray(long_walk.positions, dtype=np.float64)
    half = p.shape[0] // 2
    # the second half played at half speed: strides twice as long in time, half the speed
    t_slow = np.arange(0, p.shape[0] - half - 1, 0.5)
    slow = np.stack(
        [[np.interp(t_slow, np.arange(p.shape[0] - half), p[half:, j, k]) for k in range(3)]
         for j in range(16)]
    ).transpose(2, 0, 1)
    check = check_walk(np.concatenate([p[:half], slow]), fps)
    assert any(m.startswith("irregular strides") for m in check.problems), check.problems
    # walking in place (the root's travel removed): no walk over the ground
    in_place = p.copy()
    in_place[:, :, [0, 2]] -= in_place[:, ROOT : ROOT + 1, [0, 2]]
    check = check_walk(in_place, fps)
    assert any(m.startswith("not a walk over the ground") for m in check.problems)


def test_batch_import_with_one_bad_clip(long_walk, tmp_path):
    from evakit.cli import cli

    good = [write_bvh(long_walk, tmp_path / "walk_a.bvh")]
    g2 = Gait("walk_b", long_walk.positions[: len(long_walk.positions) // 2 + 30], long_walk.fps)
    good.append(write_bvh(g2, tmp_path / "walk_b.bvh"))
    short = Gait("short", long_walk.positions[:12], long_walk.fps)
    bad = write_bvh(short, tmp_path / "short.bvh")
    files = [good[0], bad, good[1]]
    result = import_bvh_files(files)
    assert [g.gait_id for g in result.gaits] == ["walk_a", "walk_b"]
    assert len(result.refused) == 1 and result.refused[0].path == str(bad)
    assert "holds no complete stride" in result.refused[0].reason
    assert result.refused[0].reason.startswith(str(bad))
    with pytest.raises(GaitError, match="short.bvh.*no complete stride"):
        import_bvh(files)

    runner = CliRunner()
    out = tmp_path / "lib"
    r = runner.invoke(cli, ["gait", "import", *map(str, files), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "refused" in r.stderr and "short.bvh" in r.stderr
    index = read_index(out)
    assert list(index["gait_id"]) == ["walk_a", "walk_b"]
    for col in ("speed_mps", "stride_speed_sd_mps", "displacement_speed_mps", "walk_flags"):
        assert col in index.columns
    # --strict: any refusal fails the batch and writes nothing
    strict_out = tmp_path / "strict"
    r = runner.invoke(cli, ["gait", "import", *map(str, files), "-o", str(strict_out), "--strict"])
    assert r.exit_code == 2 and "--strict" in r.output and not strict_out.exists()
    # nothing importable: exit 2 as well
    r = runner.invoke(cli, ["gait", "import", str(bad), "-o", str(tmp_path / "none")])
    assert r.exit_code == 2 and not (tmp_path / "none").exists()


def test_allow_irregular_imports_and_flags(long_walk, tmp_path):
    p = np.asarray(long_walk.positions, dtype=np.float64).copy()
    p[:, :, [0, 2]] -= p[:, ROOT : ROOT + 1, [0, 2]]  # in place
    path = write_bvh(Gait("in_place", p.astype(np.float32), long_walk.fps), tmp_path / "ip.bvh")
    refused = import_bvh_files([path])
    assert not refused.gaits and "--allow-irregular" in refused.refused[0].reason
    kept = import_bvh_files([path], allow_irregular=True).gaits
    assert len(kept) == 1 and kept[0].meta["walk_flags"].startswith("not a walk over the ground")
