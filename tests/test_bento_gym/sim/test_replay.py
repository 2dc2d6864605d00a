import warnings

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from gymnasium.utils.env_checker import check_env

from bento_gym import record_stream
from bento_gym.envs.replay import ReplayEnv
from bento_gym.signals import SENSOR_SUBSETS


@pytest.fixture(scope="module")
def stream():
    return record_stream(seed=2, n_trials=1)


@pytest.fixture
def parquet(stream, tmp_path):
    path = tmp_path / "log.parquet"
    stream.to_parquet(path)
    return path


@pytest.mark.parametrize("sensors", ["2d", "12d", "all"])
def test_check_env_passes_without_warnings(parquet, sensors):
    env = gym.make("BentoArm/Replay-v0", stream=parquet, sensors=sensors)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def test_replays_the_stream_row_by_row(stream):
    env = gym.make("BentoArm/Replay-v0", stream=stream, sensors="8d")
    columns = list(SENSOR_SUBSETS["8d"])
    obs, info = env.reset()
    rows = [obs]
    truncated = False
    while not truncated:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert reward == 0.0 and not terminated
        rows.append(obs)
    np.testing.assert_array_equal(np.array(rows), stream[columns].to_numpy())
    assert info["time"] == stream["time"].iloc[-1]
    assert info["signals"]["shoulder_position"] == stream["shoulder_position"].iloc[-1]
    assert info["phase"] == stream["phase"].iloc[-1] and info["trial"] == 0
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(None)


def _broken(stream, tmp_path, edit):
    df = stream.iloc[:40].copy()
    df = edit(df)
    path = tmp_path / "broken.parquet"
    df.to_parquet(path)
    return path


def _string_at(column, row, value):
    def edit(df):
        df[column] = df[column].astype(object)
        df.loc[row, column] = value
        df[column] = df[column].astype(str)
        return df

    return edit


def _set(column, row, value):
    def edit(df):
        df.loc[row, column] = value
        return df

    return edit


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda df: df.drop(columns=["wrist_flexion_load"]), "missing signal.*wrist_flexion_load"),
        (_string_at("elbow_position", 5, "n/a"), r"'elbow_position' is not numeric at row 5"),
        (_set("gripper_voltage", 9, np.nan), r"'gripper_voltage' has a NaN .* row 9"),
        (_set("time", 30, 0.0), r"'time' does not strictly increase at row 30"),
    ],
    ids=["missing", "non-numeric", "nan", "time"],
)
def test_bad_files_name_column_and_row(stream, tmp_path, edit, message):
    path = _broken(stream, tmp_path, edit)
    with pytest.raises(ValueError, match=message):
        gym.make("BentoArm/Replay-v0", stream=path)


def test_bad_arguments(stream, tmp_path):
    with pytest.raises(FileNotFoundError):
        gym.make("BentoArm/Replay-v0", stream=tmp_path / "nope.parquet")
    with pytest.raises(ValueError, match="elbw_load"):
        gym.make("BentoArm/Replay-v0", stream=stream, sensors=["elbw_load"])
    with pytest.raises(ValueError, match="render_mode"):
        ReplayEnv(stream, render_mode="rgb_array")
    with pytest.raises(ValueError, match="2 rows"):
        gym.make("BentoArm/Replay-v0", stream=stream.iloc[:1])


def test_out_of_bound_readings_are_clipped(stream):
    df = stream.copy()
    df.loc[3, "elbow_temperature"] = 200.0  # a real log may hold a glitch
    env = gym.make("BentoArm/Replay-v0", stream=df, sensors="8d")
    env.reset()
    for _ in range(3):
        obs, *_ = env.step(None)
    assert obs[list(SENSOR_SUBSETS["8d"]).index("elbow_temperature")] == 80.0
    assert isinstance(df, pd.DataFrame)


def test_a_partial_log_replays_with_only_its_signals(stream, tmp_path):
    columns = ["time", "elbow_position", "elbow_load", "shoulder_position"]
    path = tmp_path / "partial.parquet"
    stream[columns].to_parquet(path)
    env = gym.make("BentoArm/Replay-v0", stream=path, sensors="2d")
    obs, info = env.reset()
    assert set(info["signals"]) == {"shoulder_position", "elbow_position", "elbow_load"}
    assert (info["trial"], info["object"], info["phase"]) == (0, "unknown", "unknown")
    np.testing.assert_array_equal(obs, stream[["elbow_position", "elbow_load"]].iloc[0])
    with pytest.raises(
        ValueError, match=r"missing signal\(s\) elbow_temperature, elbow_velocity, wrist_rot"
    ):
        gym.make("BentoArm/Replay-v0", stream=path, sensors="8d")


@pytest.mark.parametrize(
    ("raw", "hint"),
    [
        (lambda rad: rad * 180 / np.pi, "'deg'"),
        (lambda rad: rad * 4096 / (2 * np.pi) + 2048, "'ticks'"),
    ],
    ids=["deg", "ticks"],
)
def test_a_log_in_the_wrong_unit_warns_naming_signal_and_unit(stream, raw, hint):
    df = stream.copy()
    df["shoulder_position"] = raw(df["shoulder_position"])
    with pytest.warns(UserWarning, match=rf"of shoulder_position is outside .*{hint}"):
        gym.make("BentoArm/Replay-v0", stream=df, sensors=["shoulder_position"])


def test_a_csv_file_is_a_one_line_error(stream, tmp_path):
    path = tmp_path / "log.csv"
    stream.to_csv(path, index=False)
    message = r"log.csv: not a readable Parquet stream .*bento-gym import"
    with pytest.raises(ValueError, match=message):
        gym.make("BentoArm/Replay-v0", stream=path)
