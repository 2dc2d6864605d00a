"""Importing a real arm's log: units, columns, time, resampling, summary, and bad input."""

import math
import re

import numpy as np
import pandas as pd
import pytest

from bento_gym.cli import main
from bento_gym.importing import import_log, import_options, summary
from bento_gym.signals import SIGNAL_BOUNDS
from bento_gym.streams import read_stream
from bento_gym.units import to_si

POSITIONS = ["shoulder_position", "elbow_position", "wrist_flexion_position"]


def _ticks_reference(tick):
    return (tick - 2048) * 2 * math.pi / 4096


def _load_reference(raw):
    magnitude = raw % 1024
    return (-magnitude if raw >= 1024 else magnitude) / 1023


def test_units_convert_as_documented():
    ticks = np.arange(4096.0)
    si, _ = to_si(ticks, "elbow_position", "ticks")
    np.testing.assert_allclose(si, [_ticks_reference(t) for t in ticks])
    assert si[2048] == 0.0 and si[3072] == pytest.approx(math.pi / 2)
    raw = np.arange(2048.0)
    si, bad = to_si(raw, "elbow_load", "raw-load")
    assert bad is None
    np.testing.assert_allclose(si, [_load_reference(int(r)) for r in raw])
    assert (si[1023], si[1024], si[2047]) == (1.0, 0.0, -1.0)
    assert to_si(np.array([0.0, 2048.0]), "elbow_load", "raw-load")[1] == 1
    assert to_si(np.array([1.5]), "elbow_load", "raw-load")[1] == 0
    np.testing.assert_allclose(
        to_si(np.array([-90.0, 180.0]), "gripper_velocity", "deg")[0], [-math.pi / 2, math.pi]
    )
    with pytest.raises(ValueError, match=r"'ticks' is not for a load .*allowed: si, raw-load"):
        to_si(raw, "elbow_load", "ticks")


def _log(tmp_path, rng, n=250):
    """A header-less tick log at 100 Hz and its rows."""
    ticks = rng.integers(1800, 2500, size=(n, 3))
    path = tmp_path / "log.csv"
    np.savetxt(path, ticks, fmt="%d", delimiter=",")
    return path, ticks


def _options(**kw):
    return import_options(columns=",".join(POSITIONS), units="ticks", rate_hz=100, **kw)


def test_header_less_ticks_at_100_hz(tmp_path, rng):
    path, ticks = _log(tmp_path, rng)
    stream = import_log(path, _options())
    assert list(stream.columns) == ["time", "trial", "object", "phase", *POSITIONS]
    np.testing.assert_allclose(stream["time"], [i / 100 for i in range(len(ticks))])
    for j, signal in enumerate(POSITIONS):
        np.testing.assert_allclose(stream[signal], [_ticks_reference(t) for t in ticks[:, j]])
    assert (stream["trial"] == 0).all() and set(stream["object"]) == {"unknown"}
    assert stream.attrs["units"] == dict.fromkeys(POSITIONS, "ticks")
    assert stream.attrs["source_rate_hz"] == pytest.approx(100)
    assert len(stream.attrs["source_sha256"]) == 64
    path.write_text(path.read_text() + "\n\n")  # blank lines at the end are not rows
    again = import_log(path, _options())
    np.testing.assert_array_equal(again[POSITIONS].to_numpy(), stream[POSITIONS].to_numpy())


@pytest.mark.parametrize("method", ["hold", "linear"])
def test_resampling_to_30_hz(tmp_path, rng, method):
    path, _ = _log(tmp_path, rng)
    raw = import_log(path, _options())
    stream = import_log(path, _options(resample_hz=30, resample=method))
    t_in = raw["time"].to_numpy()
    expected_times = [k / 30 for k in range(10_000) if k / 30 <= t_in[-1] + 1e-12]
    np.testing.assert_allclose(stream["time"], expected_times, atol=1e-12)
    for signal in POSITIONS:
        x = raw[signal].to_numpy()
        expected = []
        for t in expected_times:
            i = max(j for j in range(len(t_in)) if t_in[j] <= t + 1e-12)
            if method == "hold" or i == len(t_in) - 1:
                expected.append(x[i])
            else:
                w = (t - t_in[i]) / (t_in[i + 1] - t_in[i])
                expected.append(x[i] + w * (x[i + 1] - x[i]))
        np.testing.assert_allclose(stream[signal], expected, atol=1e-9)


def test_headers_map_time_and_labels(tmp_path):
    path = tmp_path / "lab.csv"
    pd.DataFrame(
        {
            "t_s": [0.0, 0.02, 0.05, 0.07],
            "Shoulder Pos": [0.0, 45.0, 90.0, -30.0],
            "elbow_load": [0, 1023, 1024, 2047],
            "trial": [0, 0, 1, 1],
            "object": ["light", "light", "heavy", "heavy"],
            "notes": ["a", "b", "c", "d"],
        }
    ).to_csv(path, index=False)
    options = import_options(
        mapping="t_s=time,Shoulder Pos=shoulder_position",
        units={"shoulder_position": "deg", "elbow_load": "raw-load"},
    )
    stream = import_log(path, options)
    np.testing.assert_allclose(stream["time"], [0.0, 0.02, 0.05, 0.07])
    np.testing.assert_allclose(stream["shoulder_position"], np.deg2rad([0, 45, 90, -30]))
    np.testing.assert_allclose(stream["elbow_load"], [0.0, 1.0, 0.0, -1.0])
    assert stream["trial"].tolist() == [0, 0, 1, 1]
    assert stream["object"].tolist() == ["light", "light", "heavy", "heavy"]
    assert set(stream["phase"]) == {"unknown"}
    assert stream.attrs["ignored_columns"] == ["notes"]
    parquet = tmp_path / "lab.parquet"
    pd.read_csv(path).to_parquet(parquet)
    pd.testing.assert_frame_equal(import_log(parquet, options), stream, check_like=False)


def test_summary_reports_ranges_and_clipping(tmp_path, rng):
    lo, hi = SIGNAL_BOUNDS["elbow_position"]
    elbow = rng.uniform(lo - 0.2, hi + 0.2, size=300)
    path = tmp_path / "log.csv"
    pd.DataFrame({"elbow_position": elbow}).to_csv(path, index=False)
    text = summary(import_log(path, import_options(rate_hz=100)))
    assert "300 rows" in text and "100 Hz" in text and "--resample-hz 30" in text
    clipped = sum(1 for x in elbow if x < lo or x > hi) / len(elbow)
    assert 0.01 < clipped < 1
    row = next(line for line in text.splitlines() if line.startswith("elbow_position"))
    assert row.split()[1:] == ["si", f"{elbow.min():.4g}", f"{elbow.max():.4g}", f"{clipped:.1%}"]
    assert f"warning: {clipped:.0%} of elbow_position is outside" in text
    ticks, _ = _log(tmp_path, rng)
    text = summary(import_log(ticks, import_options(columns=POSITIONS, rate_hz=100)))
    assert "100% of shoulder_position is outside" in text and "use the unit 'ticks'" in text


def _write(content):
    def write(path):
        path.write_text(content)
        return path

    return write


BAD = [
    (_write("1,2,3\n4,5,6,7\n"), {}, r"bad.csv: row 2: 4 fields .*ragged"),
    (_write("1,2,3\n4,5\n"), {}, r"bad.csv: row 2, column 'wrist_flexion_position': empty cell"),
    (_write("1,2,3\n4,x,6\n"), {}, r"bad.csv: row 2, column 'elbow_position': .*'x'"),
    (_write(""), {}, r"bad.csv: empty file"),
    (_write("1,2\n"), {}, r"--columns names 3 fields, the file has 2"),
    (
        _write("time,elbow_position\n0,1\n0.1,2\n0.1,3\n"),
        {"--columns": None, "--rate-hz": None},
        r"bad.csv: row 4, column 'time': 0.1 does not increase",
    ),
    (_write("time,elbow_position\n"), {"--columns": None, "--rate-hz": None}, r"empty file"),
    (
        _write("a,b\n1,2\n"),
        {"--columns": None, "--map": "a=shoulder_pos"},
        r"--map: 'shoulder_pos' names no signal",
    ),
    (
        _write("a,b\n1,2\n"),
        {"--columns": None, "--map": "c=shoulder_position"},
        r"bad.csv: map names column\(s\) 'c' the file does not have; its columns: a, b",
    ),
    (_write("1,2,3\n"), {"--units": "furlongs"}, r"--units: unknown unit 'furlongs'; allowed: si"),
    (_write("1,2,3\n"), {"--rate-hz": "0"}, r"--rate-hz: expected a rate > 0 Hz, got 0"),
    (_write("1,2,3\n"), {"--rate-hz": None}, r"bad.csv: no time column"),
    (lambda path: path.mkdir() or path, {}, r"bad.csv: is a directory"),
]


@pytest.mark.parametrize(("make", "kwargs", "message"), BAD)
def test_bad_logs_are_one_line_errors(tmp_path, make, kwargs, message, capsys):
    path = make(tmp_path / "bad.csv")
    flags = {"--columns": ",".join(POSITIONS), "--units": "si", "--rate-hz": "100"} | kwargs
    argv = ["import", str(path), "--out", str(tmp_path / "s.parquet")]
    for flag, value in flags.items():
        argv += [flag, value] if value is not None else []
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert re.search(message, err), err
    assert not (tmp_path / "s.parquet").exists()


def test_cli_writes_the_stream_and_prints_the_summary(tmp_path, rng, capsys):
    path, _ = _log(tmp_path, rng)
    out = tmp_path / "s.parquet"
    argv = ["import", str(path), "--out", str(out), "--columns", ",".join(POSITIONS)]
    assert main([*argv, "--units", "ticks", "--rate-hz", "100", "--resample-hz", "30"]) == 0
    printed = capsys.readouterr().out
    assert "30 Hz (log: 100 Hz, resampled (hold))" in printed and f"wrote {out}" in printed
    stream = read_stream(out)
    pd.testing.assert_frame_equal(stream, import_log(path, _options(resample_hz=30)))
    assert stream.attrs["source"] == "log.csv"
