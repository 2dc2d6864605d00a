"""Atomic writes: unique exclusive temp files, no symlink following, durable, errors not masked."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from bento_gym.files import atomic_path, clean_stale_temps, exclusive_dir


def test_a_symlink_at_the_old_temp_name_is_not_followed(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("precious")
    target = tmp_path / "out.json"
    (tmp_path / f".out.json.{os.getpid()}.tmp").symlink_to(victim)
    with atomic_path(target) as tmp:
        assert not tmp.is_symlink() and tmp.stat().st_size == 0
        tmp.write_text("new")
    assert victim.read_text() == "precious"
    assert target.read_text() == "new" and not target.is_symlink()


def test_a_temp_file_swapped_for_a_symlink_is_refused(tmp_path):
    victim = tmp_path / "victim"
    victim.write_text("precious")
    target = tmp_path / "out"
    with pytest.raises(OSError, match="temporary file was replaced"), atomic_path(target) as tmp:
        tmp.unlink()
        tmp.symlink_to(victim)
    assert not target.exists() and victim.read_text() == "precious"
    assert [p.name for p in tmp_path.iterdir()] == ["victim"]


def test_temp_names_are_unique(tmp_path):
    with atomic_path(tmp_path / "a") as one, atomic_path(tmp_path / "a") as two:
        assert one != two
        one.write_text("1")
        two.write_text("2")
    assert (tmp_path / "a").read_text() == "1"  # the outer block finished last


def test_the_file_then_its_folder_are_fsynced(tmp_path, monkeypatch):
    synced = []
    real = os.fsync
    monkeypatch.setattr(
        os, "fsync", lambda fd: synced.append(os.readlink(f"/proc/self/fd/{fd}")) or real(fd)
    )
    with atomic_path(tmp_path / "x") as tmp:
        tmp.write_text("x")
    assert synced[-1] == str(tmp_path)
    assert synced[-2].startswith(str(tmp_path / ".x."))


def test_a_failed_unlink_does_not_mask_the_error(tmp_path, monkeypatch):
    def refuse(self, missing_ok=False):
        raise PermissionError("read-only")

    monkeypatch.setattr(Path, "unlink", refuse)
    with pytest.raises(RuntimeError, match="the real error"), atomic_path(tmp_path / "x"):
        raise RuntimeError("the real error")


def test_stale_temps_of_dead_writers_are_removed(tmp_path):
    dead = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    )
    stale = tmp_path / f".row.parquet.{int(dead.stdout)}.abc_1234.tmp"
    live = tmp_path / f".row.parquet.{os.getpid()}.xyz_5678.tmp"
    other = tmp_path / "row.parquet"
    for p in (stale, live, other):
        p.write_text("")
    assert clean_stale_temps(tmp_path) == [stale]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, other.name])


def test_the_lock_is_exclusive_and_released(tmp_path):
    with exclusive_dir(tmp_path / "d"):
        with pytest.raises(
            ValueError, match=rf"--out {tmp_path / 'd'}: in use .*pid {os.getpid()}"
        ):
            with exclusive_dir(tmp_path / "d"):
                pass
    with exclusive_dir(tmp_path / "d"):  # released
        pass
