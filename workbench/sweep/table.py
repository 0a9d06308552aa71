"""The sweep's run table: one CSV row per run, keyed by (setting, scene, seed).

    table = RunTable("out/sweep/runs.csv")
    todo = [spec for spec in specs if spec.key not in table]
    table.append(row)          # a row whose key is already there is dropped, not duplicated

Rows are appended as runs finish (one `write` per row, under an exclusive `flock`), so a
killed sweep keeps every finished run and a rerun skips them. Deduplication happens here, in
the one client that writes the table: Dask may run a task twice (its worker died after
finishing, or two processes join the same sweep), but a key is written once. A second
process appending to the same file sees the first one's rows: `append` re-reads what others
wrote since its last look, under the same lock, before deciding.

A run's random stream comes from its key (`run_seed`), not from where or when it runs, so the
table does not depend on the number of workers (timing columns aside).
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import json
import os
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

# The columns every row has, in order; each setting's parameters follow as their own columns
# (`param.<name>`), so the table reads without decoding the setting key.
KEY_COLUMNS = ("setting", "scene", "seed")
COLUMNS = (
    *KEY_COLUMNS,
    "run_seed",
    "planner",
    "status",
    "success",
    "error",
    "plan_time_s",
    "smoothing_time_s",
    "total_time_s",
    "iterations",
    "samples",
    "tree_nodes",
    "collision_checks",
    "raw_cost",
    "cost",
    "endpoint_tries",
    "wall_time_s",
)
# Columns that measure the machine rather than the run: they differ between two executions of
# the same run; everything else is a function of the run's key.
TIMING_COLUMNS = ("plan_time_s", "smoothing_time_s", "total_time_s", "wall_time_s")
PARAM_PREFIX = "param."


class RunKey(NamedTuple):
    setting: str  # `setting_key(params)`: canonical JSON of the setting's options
    scene: str  # the scene's name in the sweep (file name, or `random-<seed>`)
    seed: int  # the sweep's seed number, 1..K


def setting_key(params: Mapping[str, Any]) -> str:
    """Canonical JSON of a setting (sorted keys, no spaces): equal settings, equal keys."""
    return json.dumps(dict(params), sort_keys=True, separators=(",", ":"))


def _stable_words(text: str) -> list[int]:
    """Eight 32-bit words of SHA-256(text): the same on every machine and Python (Python's
    `hash` of a str is salted per process)."""
    digest = hashlib.sha256(text.encode("utf-8")).digest()
    return [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 32, 4)]


def run_seed(scene: str, seed: int) -> int:
    """The seed of the run's `numpy.random.Generator`: `SeedSequence` of the scene name's
    hash and the seed number.

    [decision] The setting is not mixed in: every setting meets the same random stream on a
    given (scene, seed) (common random numbers, as bench planning gives every planner the
    same seed), so the difference between two settings' rows is the settings' own, not
    sampling noise. Each run is still a function of its key alone.
    """
    if seed < 0:
        raise ValueError(f"seed: {seed} must be >= 0")
    sequence = np.random.SeedSequence([*_stable_words(scene), int(seed)])
    return int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))  # < 2**63


def row_key(row: Mapping[str, Any]) -> RunKey:
    return RunKey(str(row["setting"]), str(row["scene"]), int(row["seed"]))


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # round-trips exactly
    return " ".join(str(value).split())  # one line: an error message may hold newlines


def parse_cell(column: str, text: str) -> Any:
    """A CSV cell back to its value: numbers, booleans, empty -> None, else the string."""
    if text == "":
        return None
    if column in ("setting", "scene", "status", "error", "planner"):
        return text
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


class RunTable:
    """The CSV file of a sweep's runs, appended to as runs finish (see the module docstring).

    param_names: the swept parameters, one `param.<name>` column each (a table opened on an
    existing file keeps that file's header and refuses rows of another shape).
    """

    def __init__(self, path: str | os.PathLike, param_names: Sequence[str] = ()) -> None:
        self.path = Path(path)
        self.columns = [*COLUMNS, *(PARAM_PREFIX + name for name in param_names)]
        self._keys: set[RunKey] = set()
        self._header: list[str] | None = None
        self._offset = 0  # bytes of the file already read into _keys
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self._locked() as fh:
            self._refresh(fh)
            if self._header is None:
                fh.write(_csv_line(self.columns))
                fh.flush()
                self._offset = fh.tell()
                self._header = list(self.columns)
        if self._header != self.columns:
            raise ValueError(
                f"{self.path}: its columns ({', '.join(self._header)}) are not this sweep's "
                f"({', '.join(self.columns)}): use another --out"
            )

    def _locked(self):
        return _Locked(self.path)

    def _refresh(self, fh: io.BufferedRandom) -> None:
        """Read the lines written since the last look (by us or another process)."""
        fh.seek(self._offset)
        data = fh.read()
        complete = data[: data.rfind(b"\n") + 1]  # a line cut short by a crash is ignored
        reader = csv.reader(io.StringIO(complete.decode("utf-8")))
        for cells in reader:
            if self._header is None:
                self._header = cells
                continue
            row = dict(zip(self._header, cells, strict=False))
            self._keys.add(RunKey(row["setting"], row["scene"], int(row["seed"])))
        self._offset += len(complete)

    def __contains__(self, key: object) -> bool:
        return key in self._keys

    def __len__(self) -> int:
        return len(self._keys)

    def keys(self) -> set[RunKey]:
        with self._locked() as fh:
            self._refresh(fh)
        return set(self._keys)

    def append(self, row: Mapping[str, Any]) -> bool:
        """Write `row` unless its key is already in the table; True when written."""
        key = row_key(row)
        unknown = set(row) - set(self.columns)
        if unknown:
            raise ValueError(f"row has columns the table does not: {', '.join(sorted(unknown))}")
        with self._locked() as fh:
            self._refresh(fh)
            if key in self._keys:
                return False
            fh.seek(0, os.SEEK_END)
            fh.write(_csv_line([_cell(row.get(c)) for c in self.columns]))
            fh.flush()
            self._offset = fh.tell()
            self._keys.add(key)
        return True

    def rows(self) -> list[dict[str, Any]]:
        return read_rows(self.path)


def _csv_line(cells: Iterable[str]) -> bytes:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(list(cells))
    return buffer.getvalue().encode("utf-8")


class _Locked:
    """The table file opened for reading and appending under an exclusive flock."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __enter__(self) -> io.BufferedRandom:
        # Binary append mode: every write lands at the end (O_APPEND), offsets are bytes.
        self.fh = open(self.path, "a+b")  # noqa: SIM115
        fcntl.flock(self.fh.fileno(), fcntl.LOCK_EX)
        return self.fh

    def __exit__(self, *exc: object) -> None:
        try:
            fcntl.flock(self.fh.fileno(), fcntl.LOCK_UN)
        finally:
            self.fh.close()


def read_rows(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every complete row of a run table, typed (see `parse_cell`)."""
    with open(path, encoding="utf-8", newline="") as fh:
        text = fh.read()
    text = text[: text.rfind("\n") + 1]
    reader = csv.DictReader(io.StringIO(text))
    return [{k: parse_cell(k, v) for k, v in r.items()} for r in reader]


def iter_params(row: Mapping[str, Any]) -> Iterator[tuple[str, Any]]:
    """The (name, value) of a row's swept parameters."""
    for column, value in row.items():
        if column.startswith(PARAM_PREFIX):
            yield column[len(PARAM_PREFIX) :], value
