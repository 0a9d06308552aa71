"""Safe file writes and bounded reads: the one place the project touches the user's files.

Writes [decision, issue 12]: only to a regular file or a new path. A symlink is followed (its
target is written, the link stays); a FIFO, device, socket or directory is refused with an
`OutputError` (a ValueError: exit 2 on the CLI) naming the option. The text goes to a
temporary file beside the target and is renamed over it, so a failure never leaves a
truncated file; the temporary file is created with mode 0666 minus the umask (0644 under the
usual 022, as other tools create files) and, when a file is replaced, given that file's mode.
Where the directory is not writable but the file is, the file is rewritten in place. Callers
check their outputs with `check_writable` / `check_output_dir` before the work starts.

Reads: at most `MAX_READ_BYTES` (64 MB), only from regular files; a FIFO or a device is
refused without opening it, so `/dev/zero` or a pipe cannot block or fill the memory.
"""

from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path

MAX_READ_BYTES = 64 * 1024 * 1024
# Longest file name we make from a user's text (a scene name): well under the 255 bytes
# most file systems allow, with room for a suffix.
MAX_NAME_CHARS = 100


class OutputError(ValueError):
    """An output path that cannot or must not be written; the message names the option."""


class InputError(ValueError):
    """An input path that cannot or must not be read; the message names the file."""


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _prefix(what: str | None, path: str | os.PathLike) -> str:
    return f"{what}: {path}" if what else str(path)


def check_writable(path: str | os.PathLike, what: str | None = None) -> Path:
    """The real path a write to `path` would go to (symlinks followed), after checking that it
    is a regular file or a new name in an existing, writable directory; else OutputError."""
    where = _prefix(what, path)
    target = Path(os.path.realpath(os.fspath(path)))
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise OutputError(f"{where}: cannot write: {exc.strerror}") from None
    if st is not None:
        if not stat.S_ISREG(st.st_mode):
            raise OutputError(f"{where}: is {_kind(st.st_mode)}, not a regular file; refused")
        if not os.access(target, os.W_OK):
            raise OutputError(f"{where}: cannot write: permission denied")
        return target
    parent = target.parent
    if not parent.is_dir():
        raise OutputError(f"{where}: cannot write: the directory {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{where}: cannot write: the directory {parent} is not writable")
    return target


def check_output_dir(
    path: str | os.PathLike, what: str | None = None, *, create: bool = True
) -> Path:
    """An output directory that can be written, created with its parents when missing (with
    create=False only checked: it exists as a writable directory, or its nearest existing
    ancestor is one, so that it can be made when the results are written)."""
    where = _prefix(what, path)
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{where}: is not a directory")
    if not create and not p.exists():
        ancestor = p.absolute().parent
        while not ancestor.exists():
            ancestor = ancestor.parent
        if not ancestor.is_dir():
            raise OutputError(f"{where}: cannot create the directory: {ancestor} is not one")
        if not os.access(ancestor, os.W_OK | os.X_OK):
            raise OutputError(f"{where}: cannot create the directory: {ancestor} is not writable")
        return p
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{where}: cannot create the directory: {exc.strerror}") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputError(f"{where}: the directory is not writable")
    return p


def _temporary(directory: Path, name: str) -> tuple[int, Path]:
    """A new file beside the target, mode 0666 minus the umask (the kernel applies it)."""
    for n in range(100):
        tmp = directory / f".{name}.{os.getpid()}.{n}.tmp"
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), tmp
        except FileExistsError:
            continue
    raise OutputError(f"{directory}: cannot create a temporary file")


def write_bytes(path: str | os.PathLike, data: bytes, what: str | None = None) -> Path:
    """Write `data` to `path` safely (see the module docstring); returns the path written."""
    where = _prefix(what, path)
    target = check_writable(path, what)
    try:
        existing = os.stat(target)
    except FileNotFoundError:
        existing = None
    try:
        if existing is not None and not os.access(target.parent, os.W_OK | os.X_OK):
            _write_in_place(target, data)
            return target
        fd, tmp = _temporary(target.parent, target.name)
        done = False
        try:
            if existing is not None:
                os.fchmod(fd, stat.S_IMODE(existing.st_mode))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, target)
            done = True
        finally:
            if not done:
                tmp.unlink(missing_ok=True)
    except OSError as exc:
        raise OutputError(f"{where}: cannot write: {exc.strerror}") from None
    return target


def _write_in_place(target: Path, data: bytes) -> None:
    fd = os.open(target, os.O_WRONLY | os.O_TRUNC | os.O_NOFOLLOW | os.O_NONBLOCK)
    with os.fdopen(fd, "wb") as f:
        if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):  # swapped since the check
            raise OSError(errno.EINVAL, "not a regular file")
        f.write(data)


def write_text(path: str | os.PathLike, text: str, what: str | None = None) -> Path:
    """`write_bytes` of UTF-8 text with '\\n' line ends."""
    return write_bytes(path, text.encode("utf-8"), what)


def read_bytes(
    path: str | os.PathLike, what: str | None = None, *, limit: int = MAX_READ_BYTES
) -> bytes:
    """The bytes of a regular file of at most `limit` bytes; else InputError (a FIFO or a
    device is refused before it is opened, a file that grows past the limit while read too)."""
    where = _prefix(what, path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(f"{where}: no such file") from None
    except OSError as exc:
        raise InputError(f"{where}: cannot read: {exc.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(f"{where}: is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(f"{where}: is {_kind(st.st_mode)}, not a regular file; refused")
    too_big = f"{where}: larger than the {limit // (1024 * 1024)} MB limit for input files"
    if st.st_size > limit:
        raise InputError(f"{too_big} ({st.st_size / 1e6:.0f} MB)")
    try:
        # O_NONBLOCK: a FIFO swapped in after the check opens without waiting for a writer.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        with os.fdopen(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                raise InputError(f"{where}: is not a regular file; refused")
            data = f.read(limit + 1)
    except OSError as exc:
        raise InputError(f"{where}: cannot read: {exc.strerror}") from None
    if len(data) > limit:
        raise InputError(too_big)
    return data


def safe_file_name(name: str, suffix: str = "", fallback: str = "scene") -> str:
    """A file name made from user text: letters, digits, `_.-` only, no leading dot, at most
    MAX_NAME_CHARS characters before `suffix` (the text itself is kept in the file)."""
    slug = re.sub(r"[^A-Za-z0-9_.-]+", "-", name).strip("-.")[:MAX_NAME_CHARS].strip("-.")
    return (slug or fallback) + suffix
