"""Where write_trajectory writes: a regular file is replaced atomically (through a symlink, the
link is kept and keeps pointing at the replaced file, which keeps its permissions); a FIFO, a
character device and an open descriptor are written in place; a directory, a read-only file and
a missing directory raise and change nothing."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading

import pytest

import rigidtree
from rigidtree import Trajectory


def _trajectory() -> Trajectory:
    return Trajectory(["a", "b"], [[1.0, -0.0], [0.1, 1e300]], time=[0.0, 0.5])


def _reference(tmp_path) -> bytes:
    path = tmp_path / "reference.csv"
    rigidtree.write_trajectory(path, _trajectory())
    data = path.read_bytes()
    path.unlink()
    return data


def test_symlink_is_kept_and_its_target_replaced(tmp_path):
    expected = _reference(tmp_path)
    target = tmp_path / "target.csv"
    target.write_bytes(b"old")
    target.chmod(0o640)
    link = tmp_path / "link.csv"
    link.symlink_to("target.csv")
    before = sorted(os.listdir(tmp_path))
    rigidtree.write_trajectory(link, _trajectory())
    assert link.is_symlink() and os.readlink(link) == "target.csv"
    assert target.read_bytes() == expected
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(os.listdir(tmp_path)) == before


def test_fifo_is_written_in_place(tmp_path):
    expected = _reference(tmp_path)
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    try:
        rigidtree.write_trajectory(fifo, _trajectory())
    finally:
        if reader.is_alive():
            # The writer never opened the FIFO: let the reader see an end of file.
            try:
                os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
            except OSError:
                pass
        reader.join()
    assert got == [expected]
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert sorted(os.listdir(tmp_path)) == ["fifo.csv"]


def test_character_device_stays_a_device(tmp_path):
    device = tmp_path / "null.csv"
    made = subprocess.run(["mknod", str(device), "c", "1", "3"], capture_output=True)
    if made.returncode != 0:
        pytest.skip(f"mknod c 1 3 failed (root is needed): {made.stderr.decode().strip()}")
    rigidtree.write_trajectory(device, _trajectory())
    assert stat.S_ISCHR(os.lstat(device).st_mode)
    assert sorted(os.listdir(tmp_path)) == ["null.csv"]


def test_open_descriptor_is_written_in_place(tmp_path):
    expected = _reference(tmp_path)
    code = (
        "import rigidtree\n"
        "t = rigidtree.Trajectory(['a', 'b'], [[1.0, -0.0], [0.1, 1e300]], time=[0.0, 0.5])\n"
        "rigidtree.write_trajectory('/dev/stdout', t)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, cwd=tmp_path)
    assert out.returncode == 0, out.stderr.decode()
    assert out.stdout == expected
    assert os.listdir(tmp_path) == []


def test_directory_is_refused(tmp_path):
    (tmp_path / "adir").mkdir()
    with pytest.raises(rigidtree.TrajectoryError, match=r"adir: is a directory$"):
        rigidtree.write_trajectory(tmp_path / "adir", _trajectory())
    assert os.listdir(tmp_path / "adir") == []


def test_read_only_file_is_not_replaced(tmp_path):
    path = tmp_path / "ro.csv"
    path.write_bytes(b"old")
    path.chmod(0o444)
    with pytest.raises(PermissionError, match=r"ro.csv: is read-only: not replaced$"):
        rigidtree.write_trajectory(path, _trajectory())
    assert path.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["ro.csv"]


def test_missing_directory_is_named(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError, match=r"^nodir/sub/w.csv: directory nodir/sub does not exist$"):
        rigidtree.write_trajectory("nodir/sub/w.csv", _trajectory())
    assert os.listdir(tmp_path) == []
