"""Files written atomically, and the set of files one run leaves in an output folder.

Every file the harness writes goes to a temporary name in its own folder first and is renamed
into place with :func:`os.replace` (atomic within one file system), so neither a reader nor an
interrupted run ever sees half a file: the old file or the new one, nothing in between.

**The rule for a reused output folder.** A run owns the files it writes there, and only those:
:class:`OutputSet` lists them in the folder's manifest ``.bezier-ik-<name>.json`` (one per kind
of output, so that two commands sharing a folder keep their own files). When a run commits
its first file, the files the previous run of that kind listed are removed, so that the folder
never mixes two runs: it holds the last complete run, or the finished part of the current one
(a report lands all at once at the end; clips land one by one as each is done). Files no run
listed are never touched. Standard library only.
"""

from __future__ import annotations

import json
import os
import secrets
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType

__all__ = ["OutputSet", "atomic_path", "temporary_name", "write_text"]


def temporary_name(path: str | os.PathLike[str]) -> Path:
    """A fresh hidden name beside ``path`` with the same suffix (writers choose formats by it)."""
    final = Path(path)
    return final.with_name(f".{final.stem}.{secrets.token_hex(4)}.tmp{final.suffix}")


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path`` in one rename.

    The parent folder is created if missing. If the block raises (``KeyboardInterrupt``
    included), the temporary file is removed and ``path`` is left as it was.

    Args:
        path: The file to write.

    Yields:
        The temporary path (same folder, same suffix) to write the whole file to.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    temporary = temporary_name(final)
    try:
        yield temporary
        os.replace(temporary, final)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns ``path``."""
    with atomic_path(path) as temporary:
        temporary.write_text(text, encoding="utf-8")
    return Path(path)


@contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold Ctrl-C for the few renames of a commit, then deliver it (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, _frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught and callable(previous):
            previous(signal.SIGINT, None)
        elif caught and previous == signal.SIG_DFL:
            raise KeyboardInterrupt


class OutputSet:
    """The files one run writes into a folder, replacing those of the previous run of its kind.

    Stage each file (:meth:`stage` gives a temporary path to write), then :meth:`commit` renames
    the staged files into place. Used as a context manager it commits on success and discards
    the staged files on an exception, so a failed or interrupted run leaves the folder as the
    previous run left it (or with this run's earlier commits). See the module docstring for
    the rule.

    Args:
        folder: Output folder, created if missing.
        name: The kind of output (``"bench"``, ``"render"``): names the manifest.

    Raises:
        ValueError: ``name`` is not a plain word.
    """

    def __init__(self, folder: str | os.PathLike[str], name: str) -> None:
        if not name or not name.replace("-", "").isalnum():
            raise ValueError(f"name: expected a plain word such as 'bench', got {name!r}")
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.manifest = self.folder / f".bezier-ik-{name}.json"
        self._previous = self._read_manifest()
        self._committed: list[str] = []
        self._staged: dict[str, Path] = {}
        self._started = False

    def _read_manifest(self) -> list[str]:
        try:
            names = json.loads(self.manifest.read_text(encoding="utf-8"))["files"]
        except (OSError, ValueError, KeyError, TypeError):
            return []  # no manifest (first run here) or not ours: remove nothing
        return [n for n in names if isinstance(n, str) and self._owned(n)]

    @staticmethod
    def _owned(name: str) -> bool:
        """Whether ``name`` may be removed: a relative path that stays inside the folder."""
        parts = Path(name).parts
        return bool(parts) and not Path(name).is_absolute() and ".." not in parts

    def stage(self, filename: str) -> Path:
        """A temporary path for ``filename`` in the folder; it lands there at :meth:`commit`.

        Raises:
            ValueError: ``filename`` is absolute or leaves the folder.
        """
        if not self._owned(filename):
            raise ValueError(f"filename: expected a name inside {self.folder}, got {filename!r}")
        final = self.folder / filename
        final.parent.mkdir(parents=True, exist_ok=True)
        self._staged[filename] = temporary_name(final)
        return self._staged[filename]

    def commit(self) -> list[Path]:
        """Rename the staged files into place and update the manifest.

        The first commit of a run first removes the files of the previous run's manifest
        (those being replaced are renamed over instead).

        Returns:
            The final paths of the files committed now.
        """
        with _sigint_deferred():
            if not self._started:
                for name in self._previous:
                    if name not in self._staged:
                        (self.folder / name).unlink(missing_ok=True)
                self._started = True
            done = []
            for name, temporary in self._staged.items():
                os.replace(temporary, self.folder / name)
                if name not in self._committed:
                    self._committed.append(name)
                done.append(self.folder / name)
            self._staged.clear()
            write_text(self.manifest, json.dumps({"files": self._committed}, indent=1) + "\n")
        return done

    def discard(self) -> None:
        """Remove the staged files that were not committed."""
        for temporary in self._staged.values():
            temporary.unlink(missing_ok=True)
        self._staged.clear()

    @property
    def committed(self) -> list[Path]:
        """The files this run has committed so far, in order."""
        return [self.folder / name for name in self._committed]

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if kind is None:
            self.commit()
        else:
            self.discard()
