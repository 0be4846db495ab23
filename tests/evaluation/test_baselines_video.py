"""``python -m baselines.evaluate --video``: the animation file, its errors, and the per-period
callback of the mission runner that draws it."""

import imageio.v3 as iio
import numpy as np
import pytest
from PIL import Image

from baselines.evaluate import main
from baselines.video import DEFAULT_SIZE, HOLD_LAST, VideoRecorder, video_paths
from hqp_env.scenarios import builtin_scenario
from hqp_env.sim.mission import run_mission
from hqp_env.sim.simulation import TransportSimulation

WIDTH, HEIGHT = DEFAULT_SIZE


def _frames(path):
    return np.stack([frame[..., :3] for frame in iio.imiter(path)])


def test_video_writes_a_gif_of_the_moving_team(tmp_path, capsys):
    video = tmp_path / "clip" / "sim2.gif"
    args = ["--scenario", "sim2", "--time-limit", "3", "--out", str(tmp_path / "out")]
    assert main([*args, "--quiet", "--no-figures", "--video", str(video)]) == 0
    assert f"animation written to {video}" in capsys.readouterr().out
    assert video.read_bytes()[:6] == b"GIF89a"
    frames = _frames(video)
    # 60 periods of 0.05 s: a frame every other period (10 per simulated second), and the last.
    assert frames.shape[1:] == (HEIGHT, WIDTH, 3) and frames.dtype == np.uint8
    assert 28 <= frames.shape[0] <= 32
    changed = np.count_nonzero((frames[1:] != frames[:-1]).any(axis=-1), axis=(1, 2))
    assert min(changed) > 0, "every frame differs from the one before (the robots move)"
    assert np.count_nonzero((frames[0] != frames[-1]).any(axis=-1)) > 2000
    with Image.open(video) as image:
        assert image.info["loop"] == 0
        image.seek(image.n_frames - 1)
        assert image.info["duration"] == pytest.approx(100 + 1000 * HOLD_LAST)


@pytest.mark.parametrize("path", ["clip.mp4", "clip", "clip.gif.txt"])
def test_a_bad_video_suffix_exits_2_before_any_run(tmp_path, capsys, path):
    out = tmp_path / "out"
    args = ["--scenario", "sim2", "--out", str(out), "--quiet", "--video", str(tmp_path / path)]
    assert main(args) == 2
    error = capsys.readouterr().err
    assert error.startswith("error: --video") and ".gif or .webp" in error
    assert not out.exists(), "nothing ran"


def test_video_is_refused_with_monte_carlo(tmp_path, capsys):
    args = ["--monte-carlo", "1", "--out", str(tmp_path), "--video", str(tmp_path / "a.gif")]
    assert main(args) == 2
    assert "--monte-carlo" in capsys.readouterr().err


def test_several_runs_get_one_file_each_named_after_the_run(tmp_path):
    assert video_paths(tmp_path / "a.webp", ["sim2_hqp"]) == [tmp_path / "a.webp"]
    assert video_paths(tmp_path / "demo.GIF", ["sim1_hqp", "sim2_nullspace"]) == [
        tmp_path / "demo_sim1_hqp.GIF",
        tmp_path / "demo_sim2_nullspace.GIF",
    ]


def test_the_mission_callback_is_called_once_per_period():
    scenario = builtin_scenario("sim2").with_changes(time_limit=1.0)
    times = []

    def on_period(simulation):
        assert isinstance(simulation, TransportSimulation)
        times.append(simulation.time)

    log = run_mission(scenario, on_period=on_period)
    assert len(times) == len(log.times) == 20
    np.testing.assert_allclose(times, log.times + log.dt)  # called after each period
    assert log == run_mission(scenario), "the callback does not change the run"


def test_the_recorder_keeps_at_most_max_frames_and_writes_webp(tmp_path):
    scenario = builtin_scenario("sim2").with_changes(time_limit=2.0)
    recorder = VideoRecorder(scenario, max_frames=6)
    seen = []

    def on_period(simulation):
        recorder(simulation)
        seen.append(recorder.frames[-1])

    run_mission(scenario, on_period=on_period)
    frames = recorder.frames
    assert 2 <= len(frames) <= 6
    np.testing.assert_array_equal(frames[0], seen[0])
    np.testing.assert_array_equal(frames[-1], seen[-1])  # the last period closes the clip
    written = _frames(recorder.save(tmp_path / "clip.webp"))
    assert written.shape == (len(frames), HEIGHT, WIDTH, 3)
    assert (written[0] != written[-1]).any()
