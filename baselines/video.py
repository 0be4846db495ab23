"""Animations of evaluation runs (``python -m baselines.evaluate --video PATH``).

A :class:`VideoRecorder` is the mission runner's per-period callback
(:func:`~hqp_env.sim.mission.run_mission`'s ``on_period``): it draws the simulation with the
project's renderer (:class:`~hqp_env.rendering.render.TransportRenderer`) after every period,
so that the trails build up, keeps a frame every ``1 / fps`` s of simulated time and, at
:meth:`save`, writes them with imageio as a looping GIF or WebP, chosen by the file's suffix
(:data:`VIDEO_SUFFIXES`). The file stays small: 400 x 300 pixels, 10 frames per simulated
second played in real time, and at most ``max_frames`` frames (300, 30 s of playback). A
longer mission is sampled more sparsely and plays faster than real time: whenever one more
frame would pass the bound, every other kept frame is dropped and the sampling interval
doubled. The last period's frame always closes the animation and is held for a second. Every
frame is drawn in one shared palette of 63 colours, so that the pixels that do not move stay
the same from frame to frame and a GIF stores only what changed (the paper's Sim II: 263
frames, about 0.64 MB).

Without a display (no ``DISPLAY`` or ``WAYLAND_DISPLAY`` on Linux), ``SDL_VIDEODRIVER`` is set
to ``dummy`` before the renderer starts; nothing is ever shown on screen.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from hqp_env.scenarios import Scenario
from hqp_env.sim.simulation import TransportSimulation

__all__ = [
    "DEFAULT_FPS",
    "DEFAULT_MAX_FRAMES",
    "DEFAULT_SIZE",
    "HOLD_LAST",
    "PALETTE_COLORS",
    "VIDEO_SUFFIXES",
    "VideoRecorder",
    "check_video_path",
    "video_paths",
]

VIDEO_SUFFIXES = (".gif", ".webp")
"""The animation formats ``--video`` writes, by the file's suffix (case-insensitive)."""
DEFAULT_SIZE = (400, 300)
"""Frame (width, height) [px]."""
DEFAULT_FPS = 10.0
"""Frames kept per second of simulated time, and frames shown per second of playback."""
DEFAULT_MAX_FRAMES = 300
"""Most frames in a file: 30 s of playback at ``DEFAULT_FPS``."""
HOLD_LAST = 1.0
"""How long [s] the last frame is shown before the animation starts again."""
PALETTE_COLORS = 63
"""Colours of the palette every frame shares (a GIF's 64th is its transparent index)."""


def check_video_path(path: Path | str) -> Path:
    """``path`` as a :class:`~pathlib.Path`, if its suffix names a format of ``VIDEO_SUFFIXES``.

    Raises:
        ValueError: naming the suffix and the formats, for any other suffix.
    """
    path = Path(path)
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        found = f"suffix {path.suffix!r}" if path.suffix else "no suffix"
        raise ValueError(
            f"--video {path}: the animation is a GIF or a WebP, chosen by the file's suffix "
            f"({' or '.join(VIDEO_SUFFIXES)}); got {found}"
        )
    return path


def video_paths(path: Path | str, run_names: Sequence[str]) -> list[Path]:
    """The file of each run: ``path`` for a single run, else one file per run named after it.

    With several runs, run ``name`` goes to ``<path's stem>_<name><suffix>`` in ``path``'s
    folder: ``--video demo.gif`` over the paper's set writes ``demo_sim1_hqp.gif``,
    ``demo_sim1_leader_follower.gif``, ``demo_sim2_hqp.gif`` and ``demo_experiment_hqp.gif``.

    Raises:
        ValueError: for a suffix not in ``VIDEO_SUFFIXES``.
    """
    path = check_video_path(path)
    if len(run_names) == 1:
        return [path]
    return [path.with_name(f"{path.stem}_{name}{path.suffix}") for name in run_names]


def _headless() -> None:
    """Use SDL's dummy video driver when there is no display to talk to."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        os.environ.setdefault("SDL_VIDEODRIVER", "dummy")


class VideoRecorder:
    """Draws a mission period by period and writes the kept frames as an animation.

    Call it with the simulation after every period (it is ``run_mission``'s ``on_period``),
    then :meth:`save`.

    Args:
        scenario: the mission (the renderer's view fits it).
        dt: the mission's control period [s].
        size: frame (width, height) [px], at least the renderer's 320 x 240.
        fps: frames kept per simulated second and shown per second of playback, > 0; the
            sampling interval is a whole number of periods (at least one).
        max_frames: most frames kept, >= 2 (see the module docstring).

    Raises:
        ValueError: for a bad size, ``fps`` or ``max_frames``.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        dt: float = 0.05,
        size: tuple[int, int] = DEFAULT_SIZE,
        fps: float = DEFAULT_FPS,
        max_frames: int = DEFAULT_MAX_FRAMES,
    ) -> None:
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps must be a number of frames per second > 0, got {fps!r}")
        if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 2:
            raise ValueError(f"max_frames must be an integer >= 2, got {max_frames!r}")
        _headless()
        from hqp_env.rendering.render import TransportRenderer  # pygame starts only for a video

        self._renderer = TransportRenderer(scenario, *size)
        self._stride = max(1, round(1.0 / (fps * dt)))
        self._frame_time = self._stride * dt
        self._max_frames = max_frames
        self._periods = 0
        self._frames: list[np.ndarray] = []
        self._last: np.ndarray | None = None  # the latest period's frame, if not kept

    @property
    def frames(self) -> list[np.ndarray]:
        """The frames kept so far, each (height, width, 3) uint8 RGB, ending on the latest."""
        return self._frames if self._last is None else [*self._frames, self._last]

    def __call__(self, simulation: TransportSimulation) -> None:
        """Draw the simulation after a period; keep the frame every sampling interval."""
        frame = self._renderer.draw(simulation)
        self._last = frame
        if self._periods % self._stride == 0:
            if len(self._frames) >= self._max_frames - 1:  # leave room for the latest frame
                del self._frames[1::2]
                self._stride *= 2
            if self._periods % self._stride == 0:
                self._frames.append(frame)
                self._last = None
        self._periods += 1

    def save(self, path: Path | str) -> Path:
        """Write the kept frames to ``path`` (GIF or WebP by its suffix), looping forever.

        Returns:
            The file written (its folder is created if needed).

        Raises:
            ValueError: for a suffix not in ``VIDEO_SUFFIXES``, or before the first period.
        """
        import imageio.v3 as iio

        path = check_video_path(path)
        frames = self.frames
        if not frames:
            raise ValueError("no frame to write: the recorder has not seen a period")
        self._renderer.close()
        step = 1000.0 * self._frame_time
        durations = [round(step)] * (len(frames) - 1) + [round(step + 1000.0 * HOLD_LAST)]
        indices, palette = _shared_palette(frames)
        suffix = path.suffix.lower()
        path.parent.mkdir(parents=True, exist_ok=True)
        if suffix == ".gif":
            # Palette indices with the palette: pillow then writes each frame as the region
            # that changed, the unchanged pixels in it transparent.
            iio.imwrite(
                path,
                indices,
                extension=suffix,
                palette=palette.tobytes(),
                loop=0,
                duration=durations,
                optimize=True,
            )
        else:
            # Lossless, with libwebp's own frame differences (method 4: about 2.5 times smaller
            # than pillow's default 0, in about 2 s for 260 frames).
            iio.imwrite(
                path,
                palette[indices],
                extension=suffix,
                loop=0,
                duration=durations,
                lossless=True,
                method=4,
            )
        return path


def _shared_palette(frames: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """One palette of ``PALETTE_COLORS`` colours for every frame, from a dozen of them.

    A shared palette keeps the pixels that do not move identical from frame to frame, which
    both formats store once.

    Returns:
        The frames as palette indices, (T, height, width) uint8, and the palette,
        (colours, 3) uint8.
    """
    from PIL import Image

    sample = Image.fromarray(np.concatenate(frames[:: max(1, len(frames) // 12)], axis=0))
    reference = sample.quantize(
        PALETTE_COLORS, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE
    )
    indices = np.stack(
        [
            np.asarray(Image.fromarray(frame).quantize(palette=reference, dither=Image.Dither.NONE))
            for frame in frames
        ]
    )
    colors = reference.getpalette()[: 3 * PALETTE_COLORS]
    return indices, np.array(colors, dtype=np.uint8).reshape(-1, 3)
