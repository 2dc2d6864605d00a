"""Stream files: corrupt files are one-line errors naming the file, never altered data."""

import numpy as np
import pandas as pd
import pytest

from bento_gym.checksums import content_hash
from bento_gym.recording import record_stream
from bento_gym.streams import read_stream, write_stream


@pytest.fixture(scope="module")
def stream_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("files") / "s.parquet"
    write_stream(record_stream(0, n_trials=1), path)
    return path


def one_line(exc_info, path):
    message = str(exc_info.value)
    assert str(path) in message and "\n" not in message
    return message


def test_a_written_stream_reads_back_with_its_hash(stream_file):
    df = read_stream(stream_file)
    assert df.attrs["sha256"] == content_hash(df)


@pytest.mark.parametrize(
    "damage",
    [lambda b: b[: len(b) // 2], lambda b: b"", lambda b: np.random.default_rng(0).bytes(len(b))],
    ids=["truncated", "empty", "random"],
)
def test_unreadable_files_are_one_line_errors(stream_file, tmp_path, damage):
    bad = tmp_path / "bad.parquet"
    bad.write_bytes(damage(stream_file.read_bytes()))
    with pytest.raises(ValueError, match="not a readable Parquet stream") as exc:
        read_stream(bad)
    one_line(exc, bad)


def test_no_single_bit_flip_loads_altered_data(stream_file, tmp_path):
    data = stream_file.read_bytes()
    original = read_stream(stream_file)
    rng = np.random.default_rng(1)
    bad = tmp_path / "flipped.parquet"
    outcomes = {"error": 0, "same": 0}
    for bit in rng.choice(8 * len(data), size=80, replace=False):
        flipped = bytearray(data)
        flipped[bit // 8] ^= 1 << (bit % 8)
        bad.write_bytes(bytes(flipped))
        try:
            df = read_stream(bad)
        except ValueError as exc:
            assert str(bad) in str(exc) and "\n" not in str(exc)
            outcomes["error"] += 1
            continue
        # A flip that loads must have hit bytes that hold no data (e.g. statistics).
        pd.testing.assert_frame_equal(df, original, check_exact=True, obj=f"bit {bit}")
        outcomes["same"] += 1
    assert outcomes["error"] > 0


def test_a_directory_is_not_a_stream(tmp_path):
    with pytest.raises(IsADirectoryError, match="is a directory"):
        read_stream(tmp_path)


def stream_with(stream_file, column, values):
    df = read_stream(stream_file)
    df.attrs.clear()
    df[column] = values
    return df


def test_trials_beyond_exact_integers_are_refused(stream_file, tmp_path):
    df = stream_with(stream_file, "trial", np.full(len(read_stream(stream_file)), 2**63, np.uint64))
    path = write_stream(df, tmp_path / "big_trial.parquet")
    with pytest.raises(ValueError, match=r"'trial' is out of range .* at row 0") as exc:
        read_stream(path)
    one_line(exc, path)


@pytest.mark.parametrize(
    "make",
    [
        lambda n: np.ones(n, bool),
        lambda n: np.ones(n, complex),
        lambda n: pd.date_range("2020-01-01", periods=n, freq="s"),
    ],
    ids=["bool", "complex", "datetime"],
)
def test_non_real_columns_are_refused(stream_file, make):
    df = stream_with(stream_file, "shoulder_position", make(len(read_stream(stream_file))))
    with pytest.raises(
        ValueError, match=r"'shoulder_position' has dtype .*; expected real numbers"
    ):
        read_stream(df)
