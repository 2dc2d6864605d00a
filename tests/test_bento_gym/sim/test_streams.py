import os

import numpy as np
import pandas as pd
import pytest

from bento_gym import read_stream, record_stream
from bento_gym.arm import BIN_SHOULDER, MODEL_VERSION, OBJECTS
from bento_gym.recording import simulate_streams
from bento_gym.signals import SIGNALS
from bento_gym.streams import COLUMNS, stream_path, validate_stream, write_stream


@pytest.fixture(scope="module")
def session():
    """The paper's session: 90 shuffled trials, simulated once for every check below."""
    return record_stream(seed=11, n_trials=90)


@pytest.fixture(scope="module")
def short():
    return record_stream(seed=4, n_trials=4)


def _carried(df):
    return df[df["phase"] == "carry"]


@pytest.mark.slow
def test_every_trial_of_a_session_sorts_its_object(session):
    objects = session.groupby("trial")["object"].first()
    landed = pd.Series(session.attrs["landed"], index=objects.index)
    success = float((landed == objects).mean())
    print(f"success rate: {success:.3f} over {len(objects)} trials")
    assert success == 1.0
    assert objects.value_counts().to_dict() == {"light": 30, "medium": 30, "heavy": 30}
    assert session["time"].iloc[-1] > 16 * 60
    durations = session.groupby("trial")["time"].agg(lambda t: t.max() - t.min())
    assert 10.0 <= durations.mean() <= 12.0
    assert durations.nunique() > 10  # no two trials alike


@pytest.mark.slow
def test_signals_depend_on_the_object_as_physics_says(session):
    carried = _carried(session)
    by_mass = sorted(OBJECTS, key=lambda name: OBJECTS[name].mass)
    elbow = carried.groupby("object")["elbow_load"].apply(lambda x: x.abs().mean())[by_mass]
    shoulder = carried.groupby("object")["shoulder_load"].apply(lambda x: x.abs().mean())[by_mass]
    assert elbow.is_monotonic_increasing and elbow.iloc[-1] > 1.5 * elbow.iloc[0]
    assert shoulder.is_monotonic_increasing
    # Each bin at its own shoulder angle: where the object is released.
    released = session[session["phase"] == "release"].groupby("object")["shoulder_position"]
    for name, angle in BIN_SHOULDER.items():
        assert released.median()[name] == pytest.approx(angle, abs=0.03)


@pytest.mark.slow
def test_temperature_drifts_and_voltage_sags_over_a_session(session):
    first, last = session.iloc[:30], session.iloc[-30:]
    drift = last["elbow_temperature"].median() - first["elbow_temperature"].median()
    assert drift >= 1.0
    assert session["elbow_voltage"].min() < session["elbow_voltage"].max()
    assert session[list(SIGNALS)].notna().all().all()


def test_same_seed_same_stream_and_schema(short):
    again = record_stream(seed=4, n_trials=4)
    pd.testing.assert_frame_equal(short, again)
    assert again.attrs == short.attrs
    other = record_stream(seed=5, n_trials=4)
    assert not short[list(SIGNALS)].iloc[:200].equals(other[list(SIGNALS)].iloc[:200])
    assert tuple(short.columns) == COLUMNS
    assert short["time"].dtype == np.float64 and short["trial"].dtype == np.int64
    assert all(short[s].dtype == np.float64 for s in SIGNALS)
    assert (np.diff(short["time"]) > 0).all()
    assert sorted(short["trial"].unique()) == [0, 1, 2, 3]
    assert short.attrs["model_version"] == MODEL_VERSION


def test_validate_names_column_and_row(short):
    df = short.iloc[:50].copy()
    with pytest.raises(ValueError, match=r"missing signal.*elbow_load"):
        validate_stream(df.drop(columns="elbow_load"), SIGNALS)
    bad = df.copy()
    bad["shoulder_velocity"] = bad["shoulder_velocity"].astype(object)
    bad.loc[7, "shoulder_velocity"] = "fast"
    with pytest.raises(ValueError, match=r"'shoulder_velocity' is not numeric at row 7"):
        validate_stream(bad)
    bad = df.copy()
    bad.loc[12, "gripper_temperature"] = np.nan
    with pytest.raises(ValueError, match=r"'gripper_temperature' has a NaN .* row 12"):
        validate_stream(bad)
    bad = df.copy()
    bad.loc[20, "time"] = bad.loc[19, "time"]
    with pytest.raises(ValueError, match=r"'time' does not strictly increase at row 20"):
        validate_stream(bad)
    with pytest.raises(TypeError, match="DataFrame"):
        validate_stream(df.to_numpy())


def test_read_stream_round_trips_parquet(short, tmp_path):
    path = tmp_path / "s.parquet"
    short.to_parquet(path)
    pd.testing.assert_frame_equal(read_stream(path), short, check_like=False)
    with pytest.raises(FileNotFoundError):
        read_stream(tmp_path / "missing.parquet")


def test_simulate_streams_writes_atomically_and_reuses(tmp_path):
    paths = simulate_streams([1, 2], n_trials=1, out_dir=tmp_path, jobs=2)
    assert paths == [stream_path(tmp_path, s, 1) for s in (1, 2)]
    assert [p.name for p in paths] == [
        "stream_seed1_trials1.parquet",
        "stream_seed2_trials1.parquet",
    ]
    assert sorted(os.listdir(tmp_path)) == [p.name for p in paths]  # no temporary files left
    df = read_stream(paths[0])
    pd.testing.assert_frame_equal(df, record_stream(1, 1))
    assert df.attrs["model_version"] == MODEL_VERSION
    stamps = [p.stat().st_mtime_ns for p in paths]
    assert simulate_streams([1, 2], n_trials=1, out_dir=tmp_path, jobs=1) == paths
    assert [p.stat().st_mtime_ns for p in paths] == stamps  # reused, not simulated again
    # A file from another model version is simulated again.
    old = df.copy()
    old.attrs["model_version"] = "an older model"
    write_stream(old, paths[0])
    simulate_streams([1], n_trials=1, out_dir=tmp_path, jobs=1)
    assert read_stream(paths[0]).attrs["model_version"] == MODEL_VERSION


@pytest.mark.parametrize(
    "foreign",
    [
        lambda df, path: df.to_parquet(path),  # a user's own log: no recording metadata
        write_stream,  # seed 4's recording renamed as seed 0's
        lambda df, path: path.write_text("t,shoulder\n0,2048\n"),  # not Parquet at all
    ],
    ids=["no-metadata", "other-seed", "csv"],
)
def test_simulate_streams_never_overwrites_a_foreign_file(short, tmp_path, foreign):
    assert short.attrs["seed"] == 4
    path = stream_path(tmp_path, 0, 4)
    foreign(short.copy(), path)
    before = path.read_bytes()
    with pytest.raises(ValueError, match=rf"{path.name}: not a stream simulated for seed 0"):
        simulate_streams([0], n_trials=4, out_dir=tmp_path, jobs=1)
    assert path.read_bytes() == before


def test_simulate_streams_bad_arguments(tmp_path):
    with pytest.raises(ValueError, match="n_trials"):
        simulate_streams([1], n_trials=0, out_dir=tmp_path)
    with pytest.raises(ValueError, match="jobs"):
        simulate_streams([1], n_trials=1, out_dir=tmp_path, jobs=0)
    with pytest.raises(TypeError, match="seed"):
        record_stream(seed="zero", n_trials=1)


def test_read_stream_reads_only_the_needed_signals(short, tmp_path):
    path = tmp_path / "s.parquet"
    short.drop(columns=["object", "phase"]).to_parquet(path)
    df = read_stream(path, ["wrist_flexion_load", "elbow_position"])
    assert list(df.columns) == [
        "time",
        "trial",
        "object",
        "phase",
        "elbow_position",
        "wrist_flexion_load",
    ]
    assert (df["object"] == "unknown").all() and (df["phase"] == "unknown").all()
    np.testing.assert_array_equal(df["elbow_position"], short["elbow_position"])
    np.testing.assert_array_equal(df["trial"], short["trial"])
    with pytest.raises(ValueError, match=r"missing signal\(s\) shoulder_load$"):
        read_stream(short[["time", "elbow_load"]], ["elbow_load", "shoulder_load"])
    with pytest.raises(ValueError, match="no signal column"):
        read_stream(short[["time", "trial"]])
