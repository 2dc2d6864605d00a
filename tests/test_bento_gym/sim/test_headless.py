"""Headless by default: MUJOCO_GL=egl without a display, and no abort on render_mode="human"."""

import os
import subprocess
import sys

import gymnasium as gym
import pytest

from bento_gym.display import has_display

_DISPLAY_VARS = ("DISPLAY", "WAYLAND_DISPLAY", "MUJOCO_GL", "PYOPENGL_PLATFORM")
linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux display rule")

_PRINT_BACKEND = "import os, bento_gym; print(os.environ.get('MUJOCO_GL'))"


def _run(code: str, **env: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter without any display or GL variable, plus ``env``."""
    clean = {k: v for k, v in os.environ.items() if k not in _DISPLAY_VARS} | env
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=clean, timeout=600
    )


@linux_only
@pytest.mark.parametrize(
    ("env", "expected"),
    [
        ({}, "egl"),  # headless: the EGL default
        ({"DISPLAY": ":0"}, "None"),  # a display: MuJoCo's own default (GLFW)
        ({"WAYLAND_DISPLAY": "wayland-0"}, "None"),
        ({"MUJOCO_GL": "osmesa"}, "osmesa"),  # the user's choice is kept
    ],
)
def test_import_sets_egl_only_when_headless_and_unset(env, expected):
    result = _run(_PRINT_BACKEND, **env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == expected


@linux_only
def test_has_display_follows_the_environment(monkeypatch):
    for name in _DISPLAY_VARS:
        monkeypatch.delenv(name, raising=False)
    assert not has_display()
    monkeypatch.setenv("WAYLAND_DISPLAY", "wayland-0")
    assert has_display()
    monkeypatch.setenv("WAYLAND_DISPLAY", "")
    monkeypatch.setenv("DISPLAY", ":1")
    assert has_display()


@linux_only
def test_human_render_mode_without_display_is_a_one_line_error(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match=r"render_mode='human'.*rgb_array") as exc:
        gym.make("BentoArm/Sorting-v0", n_trials=1, render_mode="human")
    assert "\n" not in str(exc.value)
    env = gym.make("BentoArm/Sorting-v0", n_trials=1)
    assert env.metadata["render_modes"] == ["rgb_array", "depth_array"]
    env.close()


@linux_only
@pytest.mark.slow
def test_default_check_env_passes_headless_in_a_fresh_process():
    code = (
        "import warnings, gymnasium as gym, bento_gym\n"
        "from gymnasium.utils.env_checker import check_env\n"
        "env = gym.make('BentoArm/Sorting-v0', n_trials=1, width=64, height=48)\n"
        "with warnings.catch_warnings(record=True):\n"
        "    warnings.simplefilter('always')\n"
        "    check_env(env.unwrapped)\n"
        "print('checked')\n"
    )
    result = _run(code)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip().endswith("checked")
