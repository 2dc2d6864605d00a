import imageio.v3 as iio
import pytest

from bento_gym import cli
from bento_gym.rendering import render_trials


def test_render_writes_a_gif_of_a_trial(tmp_path):
    path = render_trials(tmp_path / "trial.gif", seed=0, trials=1, fps=2, width=64, height=48)
    frames = iio.imread(path)
    assert frames.shape[1:] == (48, 64, 3)
    assert 18 <= len(frames) <= 28  # a ~10-12 s trial at 2 frames per second
    assert frames[0].std() > 5 and abs(frames[0].astype(int) - frames[len(frames) // 2]).mean() > 0


@pytest.mark.parametrize(
    "args",
    [["--out", "x.png"], ["--trials", "0"], ["--fps", "7"], ["--width", "5"]],
    ids=["suffix", "trials", "fps", "size"],
)
def test_render_bad_input_is_one_line(tmp_path, capsys, args):
    argv = ["render", "--out", str(tmp_path / "t.gif"), *args]
    if args[0] == "--out":
        argv = ["render", "--out", str(tmp_path / args[1])]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("bento-gym render: error:") and "\n" not in err


def test_simulate_command_writes_streams(tmp_path, capsys):
    assert (
        cli.main(
            ["simulate", "--streams", "2", "--trials", "1", "--out", str(tmp_path), "--jobs", "1"]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "1/1 objects in their bins" in out
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "stream_seed0_trials1.parquet",
        "stream_seed1_trials1.parquet",
    ]
    assert cli.main(["simulate", "--streams", "0", "--out", str(tmp_path)]) == 2
