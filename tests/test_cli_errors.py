"""The command line's environment errors: one line each, exit code 2, checked before work."""

import importlib.util

import gymnasium as gym
import pytest

import bento_gym  # noqa: F401 - registers the envs
from bento_gym import cli

CONFIG = """
[streams]
seeds = [0]
trials = 3

[tile_coding]
tiles = [4]
tilings = [4]
memory = [256]
"""


def one_line_error(capsys, argv, expected):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert expected in err, err
    return err


def test_a_config_path_that_is_a_directory(tmp_path, capsys):
    one_line_error(capsys, ["run", str(tmp_path), "--out", str(tmp_path / "o")], "Is a directory")


def test_an_out_dir_that_cannot_be_created(tmp_path, capsys):
    config = tmp_path / "c.toml"
    config.write_text(CONFIG)
    (tmp_path / "file").write_text("")
    argv = ["run", str(config), "--out", str(tmp_path / "file" / "out"), "--quiet"]
    one_line_error(capsys, argv, "Not a directory")


def test_an_unreachable_scheduler_is_found_before_simulating(tmp_path, capsys):
    pytest.importorskip("distributed")
    config = tmp_path / "c.toml"
    config.write_text(CONFIG)
    out = tmp_path / "out"
    argv = ["run", str(config), "--out", str(out), "--quiet"]
    argv += ["--backend", "dask", "--scheduler", "tcp://127.0.0.1:9"]
    one_line_error(capsys, argv, "--scheduler tcp://127.0.0.1:9: cannot connect")
    assert not out.exists()


def test_plot_of_a_wrong_dir_names_results_parquet(tmp_path, capsys):
    one_line_error(
        capsys,
        ["plot", str(tmp_path / "wrong")],
        f"{tmp_path}/wrong/results.parquet does not exist",
    )


@pytest.mark.skipif(
    importlib.util.find_spec("imageio_ffmpeg") is not None, reason="the ffmpeg plugin is installed"
)
def test_render_mp4_without_ffmpeg_refuses_up_front(tmp_path, capsys):
    one_line_error(
        capsys, ["render", "--out", str(tmp_path / "x.mp4")], "pip install 'imageio[ffmpeg]'"
    )
    assert not (tmp_path / "x.mp4").exists()


def test_memory_gib_refuses_a_run_above_it(tmp_path, capsys):
    config = tmp_path / "c.toml"
    config.write_text(CONFIG)
    argv = ["run", str(config), "--out", str(tmp_path / "o"), "--memory-gib", "0.001", "--quiet"]
    expected = "[tile_coding] tiles=4, tilings=4, memory=256, offsets='asymmetric' at 2d: a run"
    one_line_error(capsys, argv, expected)


def test_sorting_env_bounds_n_trials():
    with pytest.raises(ValueError, match=r"n_trials must be in 1\.\.100000, got 1000000000000"):
        gym.make("BentoArm/Sorting-v0", n_trials=10**12)


def test_a_full_disk_is_one_line(tmp_path, capsys, monkeypatch):
    import errno

    from bento_gym.experiment import runner

    def full(df, path):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(runner, "write_parquet_atomic", full)
    config = tmp_path / "c.toml"
    config.write_text(
        CONFIG.replace("[tile_coding]", '[sensors]\nsubsets = ["2d"]\n\n[tile_coding]')
    )
    argv = ["run", str(config), "--out", str(tmp_path / "o"), "--jobs", "1", "--quiet"]
    one_line_error(capsys, argv, "No space left on device")
