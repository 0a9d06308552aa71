"""Safe writes and bounded reads (issue 12, items 2 and 3), on real files, links and FIFOs."""

from __future__ import annotations

import os
import stat

import pytest

from workbench.fileio import (
    MAX_READ_BYTES,
    InputError,
    OutputError,
    check_writable,
    read_bytes,
    safe_file_name,
    write_text,
)


def test_a_new_file_gets_0666_minus_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_text(tmp_path / "new.json", "{}\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.json").st_mode) == 0o644


def test_a_replaced_file_keeps_its_mode(tmp_path):
    p = tmp_path / "out.json"
    p.write_text("old")
    os.chmod(p, 0o640)
    write_text(p, "new")
    assert p.read_text() == "new"
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o640


def test_a_symlink_is_followed_not_replaced(tmp_path):
    target = tmp_path / "target.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target.name)
    write_text(link, "new")
    assert link.is_symlink() and os.readlink(link) == "target.json"
    assert target.read_text() == "new"


def test_a_fifo_is_refused_and_left_in_place(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(
        OutputError, match=r"--json: .*pipe: is a FIFO \(named pipe\), not a regular"
    ):
        write_text(fifo, "x", "--json")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.parametrize(("path", "reason"), [("/dev/null", "a device"), ("/", "a directory")])
def test_devices_and_directories_are_refused(path, reason):
    with pytest.raises(OutputError, match=reason):
        check_writable(path, "--out")


def test_a_missing_directory_is_refused_before_writing(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        check_writable(tmp_path / "no" / "such" / "file.json")


def test_no_temporary_file_is_left_behind(tmp_path):
    write_text(tmp_path / "a.json", "1")
    write_text(tmp_path / "a.json", "2")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def test_reading_a_device_or_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)  # no writer: opening it for reading would block forever
    with pytest.raises(InputError, match="is a FIFO"):
        read_bytes(fifo)
    with pytest.raises(InputError, match="is a device"):
        read_bytes("/dev/zero")


def test_reading_more_than_the_limit_is_refused(tmp_path):
    big = tmp_path / "big.json"
    with open(big, "wb") as f:
        f.truncate(MAX_READ_BYTES + 1)  # sparse: no 64 MB written to the disk
    with pytest.raises(InputError, match="larger than the 64 MB limit"):
        read_bytes(big)
    assert read_bytes(big, limit=MAX_READ_BYTES + 1)[:1] == b"\0"


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("My scene / 1", "My-scene-1"),
        ("..", "scene"),
        ("../../etc/passwd", "etc-passwd"),
        ("", "scene"),
    ],
)
def test_safe_file_names(name, expected):
    assert safe_file_name(name) == expected


def test_a_300_character_name_gives_a_short_file_name():
    assert len(safe_file_name("x" * 300, ".json")) == 105


def test_an_upload_over_the_limit_is_refused_by_the_page_loader():
    from workbench.server.app import parse_scene_bytes

    with pytest.raises(ValueError, match="big.json: larger than the 64 MB limit"):
        parse_scene_bytes("big.json", b" " * (MAX_READ_BYTES + 1))


def test_an_output_directory_is_only_checked_when_asked_not_to_create(tmp_path):
    from workbench.fileio import check_output_dir

    check_output_dir(tmp_path / "a" / "b", create=False)
    assert not (tmp_path / "a").exists()
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="is not one"):
        check_output_dir(tmp_path / "file" / "sub", create=False)
    assert check_output_dir(tmp_path / "a" / "b").is_dir()
