import hashlib
import json
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from bento_gym import cli, dataset
from bento_gym.streams import COLUMNS, read_stream, write_stream

ROOT = Path(__file__).resolve().parents[3]


def _reference_content_hash(df):
    """The manifest's content-hash rule, written out plainly."""
    digest = hashlib.sha256()
    for column in COLUMNS:
        digest.update(column.encode() + b"\0")
        if column in ("object", "phase"):
            for text in df[column]:
                digest.update(len(text.encode()).to_bytes(4, "little") + text.encode())
        elif column == "trial":
            digest.update(np.asarray(df[column], dtype="<i8").tobytes())
        else:
            digest.update(np.asarray(df[column], dtype="<f8").tobytes())
    attrs = {"landed": df.attrs["landed"], "model_version": df.attrs["model_version"]}
    attrs["seed"] = df.attrs["seed"]
    digest.update(json.dumps(attrs, sort_keys=True, separators=(",", ":")).encode())
    return digest.hexdigest()


def test_shipped_dataset_matches_its_manifest_and_the_paper_config():
    data = dataset.load_dataset("paper_icorr2017")  # checks every file's SHA-256
    config = tomllib.loads((ROOT / "configs" / "paper_icorr2017.toml").read_text())["streams"]
    assert [s.seed for s in data.streams] == config["seeds"]
    assert {s.trials for s in data.streams} == {config["trials"]}
    for stream in data.streams:
        assert hashlib.sha256(stream.path.read_bytes()).hexdigest() == stream.file_sha256
        df = read_stream(stream.path)
        assert len(df) == stream.rows
        assert _reference_content_hash(df) == stream.content_sha256
        assert df.attrs["model_version"] == data.model_version
        assert stream.path.stat().st_size < 3e6  # a few MB at most
    contents = "\n".join(s.content_sha256 for s in data.streams).encode()
    assert data.checksum == hashlib.sha256(contents).hexdigest()
    assert data.paths == [s.path for s in data.streams]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A one-trial dataset built in a temporary folder: (root, name)."""
    root = tmp_path_factory.mktemp("datasets")
    dataset.build_dataset("tiny", seeds=[3], trials=1, version="test", root=root)
    return root, "tiny"


def _copy(tiny, tmp_path):
    root, name = tiny
    shutil.copytree(root / name, tmp_path / name)
    return tmp_path, name


def test_content_hash_does_not_depend_on_the_encoding(tiny, tmp_path):
    root, name = tiny
    stream = dataset.load_dataset(name, root).streams[0]
    df = read_stream(stream.path)
    plain = write_stream(df, tmp_path / "plain.parquet")  # default Parquet options
    assert dataset.content_sha256(read_stream(plain)) == stream.content_sha256
    assert dataset.file_sha256(plain) != stream.file_sha256


def test_verify_reproduces_and_detects_a_changed_value(tiny, tmp_path):
    root, name = tiny
    [result] = dataset.verify(name, root)
    assert result.reproduced and result.difference is None
    # A canonical stream made elsewhere, differing from this machine's by one ulp at one row.
    root, name = _copy(tiny, tmp_path)
    manifest_path = root / name / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    entry = manifest["streams"][0]
    path = root / name / entry["file"]
    df = read_stream(path)
    row = len(df) // 2
    df.loc[row, "elbow_load"] = np.nextafter(df.loc[row, "elbow_load"], np.inf)
    dataset._write_canonical(df, path)
    entry["file_sha256"] = dataset.file_sha256(path)
    entry["content_sha256"] = dataset.content_sha256(read_stream(path))
    manifest["checksum"] = hashlib.sha256(entry["content_sha256"].encode()).hexdigest()
    manifest_path.write_text(json.dumps(manifest))
    [result] = dataset.verify(name, root)
    assert not result.reproduced
    assert result.difference.startswith(f"row {row} (time ")
    assert "column 'elbow_load'" in result.difference


def test_a_changed_byte_or_a_bad_manifest_is_refused(tiny, tmp_path):
    root, name = _copy(tiny, tmp_path)
    path = dataset.load_dataset(name, root).paths[0]
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match=rf"{path.name} does not match its SHA-256"):
        dataset.load_dataset(name, root)
    with pytest.raises(ValueError, match=r"dataset 'nope' not found .* available: \['tiny'\]"):
        dataset.load_dataset("nope", root)
    with pytest.raises(TypeError, match="dataset name must be a str"):
        dataset.load_dataset(3, root)
    (root / name / "manifest.json").write_text("[]")
    with pytest.raises(ValueError, match=r"manifest\.json: a dataset manifest needs the keys"):
        dataset.load_dataset(name, root)


def test_first_difference_reports_lengths_and_attrs(tiny):
    root, name = tiny
    df = read_stream(dataset.load_dataset(name, root).paths[0])
    assert dataset.first_difference(df, df.copy()) is None
    shorter = df.iloc[:-1].copy()
    shorter.attrs = dict(df.attrs)
    assert dataset.first_difference(df, shorter).startswith(f"{len(df)} rows != {len(df) - 1}")
    other = df.copy()
    other.attrs = dict(df.attrs, landed=["none"])
    assert dataset.first_difference(df, other).startswith("attrs['landed']")
    zero = df.copy()
    zero.attrs = dict(df.attrs)
    zero.loc[0, "shoulder_velocity"] = -0.0 if df.loc[0, "shoulder_velocity"] == 0.0 else 0.0
    assert "row 0 " in dataset.first_difference(df, zero)  # -0.0 and 0.0 differ bit for bit


def test_simulate_verify_command(tiny, monkeypatch, capsys):
    root, name = tiny
    monkeypatch.setattr(dataset, "DATA_DIR", root)
    assert cli.main(["simulate", "--verify", "--dataset", name]) == 0
    out = capsys.readouterr().out
    assert "stream seed 3 (1 trials): reproduced bit for bit" in out
    assert "this machine reproduces the dataset" in out
