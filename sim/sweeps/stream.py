"""The JSON-lines stream of a sweep: one row per finished trial, written as it finishes.

:class:`StreamWriter` appends each row as one line with a single ``write`` call on a file
opened for appending, and flushes it to the operating system, so a killed process (even
``kill -9``) loses only the trials still in flight, and at worst leaves the last line torn
(it never interleaves or breaks a line in the middle). :func:`read_rows` reads any stream back
and drops a torn last line (it raises :class:`StreamError` for a broken line elsewhere, which
this writer never leaves); :func:`repair` cuts a torn tail off before appending again, and
:func:`sorted_rows` returns the rows in a given order without holding the stream in memory.
An operating-system crash may lose the last rows the OS had not yet written to disk.

Beside the stream, ``sweep.json`` (:func:`write_manifest`, written atomically) records the
sweep's factors and its trial ids in order, so a report can say how much of it is done.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._files import atomic_path, write_text
from ..records import jsonable

__all__ = [
    "MANIFEST",
    "STREAM",
    "TRAJECTORIES",
    "StreamError",
    "StreamWriter",
    "keep_only",
    "read_manifest",
    "read_rows",
    "repair",
    "sorted_rows",
    "write_manifest",
]

STREAM = "trials.jsonl"
"""File name of the stream in a sweep's folder."""
TRAJECTORIES = "trajectories.jsonl"
"""File name of the optional trajectories (``id``, ``times``, ``qpos`` per line)."""
MANIFEST = "sweep.json"
"""File name of the sweep's description (factors, trial ids in order)."""


class StreamError(ValueError):
    """A stream that cannot be read: the message names the file and line."""


def _line(row: Mapping[str, Any]) -> bytes:
    return (json.dumps(jsonable(row), allow_nan=False, separators=(",", ":")) + "\n").encode()


class StreamWriter:
    """Appends rows to a JSON-lines file, one whole line per ``write``, flushed.

    Args:
        path: The file; created if missing.
        fresh: Start the file empty (else append).
    """

    def __init__(self, path: str | Path, *, fresh: bool = False) -> None:
        self.path = Path(path)
        flags = os.O_WRONLY | os.O_CREAT | os.O_APPEND | (os.O_TRUNC if fresh else 0)
        self._fd: int | None = os.open(self.path, flags, 0o644)

    def write(self, row: Mapping[str, Any]) -> None:
        """Append one row as one line (unbuffered: in the OS when this returns)."""
        if self._fd is None:
            raise ValueError(f"{self.path}: the stream is closed")
        data = _line(row)
        written = os.write(self._fd, data)
        while written < len(data):  # a short write: only on a full disk or a signal
            written += os.write(self._fd, data[written:])

    def close(self) -> None:
        """Close the file (its rows are already written)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> StreamWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class _Line:
    number: int
    offset: int
    row: dict[str, Any]


def _lines(path: Path) -> Iterator[_Line]:
    """Every whole line's row, with its line number and byte offset; drops a torn last line."""
    with path.open("rb") as handle:
        number, offset = 0, 0
        for raw in handle:
            number += 1
            if not raw.endswith(b"\n"):
                return  # torn: the writer was killed inside its last write
            try:
                row = json.loads(raw)
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise StreamError(f"{path}: line {number} is not a JSON row ({exc})") from None
            if not isinstance(row, dict) or "id" not in row:
                raise StreamError(f"{path}: line {number} is not a trial row with an 'id'")
            yield _Line(number, offset, row)
            offset += len(raw)


def read_rows(path: str | Path) -> Iterator[dict[str, Any]]:
    """The rows of a stream, in file order (a torn last line dropped).

    Raises:
        StreamError: A broken line before the last one, or a line that is not a row.
        FileNotFoundError: No such stream.
    """
    for line in _lines(Path(path)):
        yield line.row


def repair(path: str | Path) -> int:
    """Cut a torn last line off a stream, so that appending goes on from a whole line.

    Returns:
        The number of bytes cut (0 when the stream ends with a whole line or is missing).
    """
    path = Path(path)
    if not path.exists():
        return 0
    data_end = path.stat().st_size
    with path.open("rb+") as handle:
        if data_end == 0:
            return 0
        handle.seek(max(0, data_end - 1))
        if handle.read(1) == b"\n":
            return 0
        # Scan back for the last newline, in blocks.
        end = data_end
        while end > 0:
            start = max(0, end - 65536)
            handle.seek(start)
            block = handle.read(end - start)
            cut = block.rfind(b"\n")
            if cut >= 0:
                handle.truncate(start + cut + 1)
                return data_end - (start + cut + 1)
            end = start
        handle.truncate(0)
        return data_end


def keep_only(path: str | Path, ids: Iterable[str]) -> int:
    """Rewrite a JSON-lines file (atomically) with only the first line of each id in ``ids``.

    A torn last line goes too. Returns the number of lines dropped (0 when the file is missing).
    """
    path = Path(path)
    if not path.exists():
        return 0
    keep, seen, dropped = set(ids), set(), 0
    with atomic_path(path) as tmp, tmp.open("wb") as out:
        for line in _lines(path):
            tid = line.row["id"]
            if tid in keep and tid not in seen:
                seen.add(tid)
                out.write(_line(line.row))
            else:
                dropped += 1
    return dropped


def sorted_rows(
    path: str | Path, order: Sequence[str] = ()
) -> tuple[Iterator[dict[str, Any]], dict[str, int]]:
    """The rows of a stream, each id once, in the order of ``order``, without holding them.

    Ids not in ``order`` follow, in file order. The stream is read twice (offsets, then rows).

    Returns:
        The rows, and counts: ``rows`` (distinct ids), ``duplicates`` (later rows of an id,
        skipped).

    Raises:
        StreamError: As :func:`read_rows`.
    """
    path = Path(path)
    rank = {tid: k for k, tid in enumerate(order)}
    first: dict[str, tuple[int, int]] = {}
    duplicates = 0
    for line in _lines(path):
        tid = str(line.row["id"])
        if tid in first:
            duplicates += 1
            continue
        first[tid] = (rank.get(tid, len(rank) + line.number), line.offset)
    offsets = [offset for _, offset in sorted(first.values())]

    def rows() -> Iterator[dict[str, Any]]:
        with path.open("rb") as handle:
            for offset in offsets:
                handle.seek(offset)
                yield json.loads(handle.readline())

    return rows(), {"rows": len(offsets), "duplicates": duplicates}


def write_manifest(out_dir: str | Path, sweep: Mapping[str, Any], ids: Iterable[str]) -> Path:
    """Write ``sweep.json`` atomically: the sweep's factors and its trial ids in order."""
    path = Path(out_dir) / MANIFEST
    payload = {"sweep": jsonable(sweep), "trials": list(ids)}
    return write_text(path, json.dumps(payload) + "\n")


def read_manifest(out_dir: str | Path) -> dict[str, Any] | None:
    """The sweep's ``sweep.json``, or ``None`` when there is none (or it is unreadable)."""
    try:
        data = json.loads((Path(out_dir) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("trials"), list) else None
