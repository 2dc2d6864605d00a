"""Rendering sorting trials to a GIF or a video, headless.

Rendering uses ``MUJOCO_GL=egl`` when no GL backend is set, so it works on a machine without a
display.
"""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

from bento_gym.arm import CONTROL_HZ

__all__ = ["render_trials"]

_SUFFIXES = (".gif", ".mp4")
_GIF_COLOURS = 64


def render_trials(
    out: str | os.PathLike[str],
    seed: int = 0,
    trials: int = 1,
    fps: int = 10,
    width: int = 400,
    height: int = 300,
    operator: str = "scripted",
    mode: str | None = None,
) -> Path:
    """Simulate ``trials`` sorting trials with an operator and write them to ``out``.

    ``operator`` is ``"scripted"`` or ``"human"`` (``mode``: ``"sequential"`` or ``"joystick"``).

    Returns:
        The written file's path.

    Raises:
        ValueError: For an unknown suffix or an out-of-range argument.
    """
    path = Path(out)
    if path.suffix.lower() not in _SUFFIXES:
        raise ValueError(f"--out must end in {' or '.join(_SUFFIXES)}, got {path.name!r}")
    if trials < 1:
        raise ValueError(f"--trials must be >= 1, got {trials}")
    if not 1 <= fps <= CONTROL_HZ or CONTROL_HZ % fps:
        raise ValueError(f"--fps must divide {CONTROL_HZ} (1, 2, 3, 5, 6, 10, 15, 30), got {fps}")
    if not (16 <= width <= 1920 and 16 <= height <= 1080):
        raise ValueError(f"--width/--height must be in 16..1920 / 16..1080, got {width}x{height}")
    from bento_gym.operator import make_operator

    make_operator(operator, None, mode)  # a bad operator or mode fails before rendering
    if path.suffix.lower() == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise ValueError(
            f"--out {path.name}: a video needs imageio's ffmpeg plugin: "
            "pip install 'imageio[ffmpeg]' (or write a .gif)"
        )
    os.environ.setdefault("MUJOCO_GL", "egl")
    import imageio.v3 as iio

    from bento_gym.envs.sorting import SortingEnv
    from bento_gym.recording import rollout

    env = SortingEnv(n_trials=trials, render_mode="rgb_array", width=width, height=height)
    session = rollout(env, seed, operator, mode)
    frames = [env.render() for step, _ in enumerate(session) if step % (CONTROL_HZ // fps) == 0]
    env.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix.lower() == ".gif":
        _write_gif(path, frames, fps)
    else:
        iio.imwrite(path, frames, fps=fps)
    return path


def _write_gif(path: Path, frames: list, fps: int) -> None:
    """A GIF in one shared palette of ``_GIF_COLOURS`` (from the middle frame), not dithered.

    Per-frame palettes with dithering make a rendered trial ~10x larger for no visible gain.
    """
    from PIL import Image

    images = [Image.fromarray(frame) for frame in frames]
    palette = images[len(images) // 2].quantize(_GIF_COLOURS, method=Image.Quantize.MEDIANCUT)
    indexed = [image.quantize(palette=palette, dither=Image.Dither.NONE) for image in images]
    indexed[0].save(
        path, save_all=True, append_images=indexed[1:], duration=1000 / fps, loop=0, optimize=True
    )
