"""Atomic file output: a file (or a set of files) appears complete or not at all.

:func:`atomic_write` writes one file through a temporary sibling that is fsynced and renamed
over the target with :func:`os.replace` (atomic on POSIX and Windows within one file system).
:func:`atomic_bundle` stages several files in a hidden folder inside the output folder and moves
them into place only when the caller's block finished without an exception.

Every :class:`OSError` is turned into a one-line :class:`~nurbsfold.errors.ExportError` that
names the path.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path
from typing import IO, Iterator

from .errors import ExportError

_STAGING_PREFIX = ".nurbsfold-staging-"


def _message(action: str, path, exc: OSError) -> str:
    reason = exc.strerror or str(exc) or type(exc).__name__
    return f"cannot {action} {str(path)!r}: {reason}".replace("\n", " ")


def default_file_mode() -> int:
    """The mode a plainly created file would get (0o666 minus the umask)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


@contextlib.contextmanager
def atomic_write(path, mode: str = "w", encoding: str = "utf-8") -> Iterator[IO]:
    """Open ``path`` for writing so that it is replaced atomically when the block succeeds.

    Parameters
    ----------
    path:
        The target file; its folder must exist.
    mode:
        ``"w"`` (text, with ``encoding`` and ``\\n`` newlines) or ``"wb"`` (bytes).
    encoding:
        Text encoding for ``mode="w"``.

    Yields
    ------
    file object
        A temporary file in the same folder as ``path``.  On normal exit it is flushed, fsynced
        and renamed onto ``path``; on any exception it is deleted and ``path`` is untouched.

    Raises
    ------
    ExportError
        If the file cannot be created, written or renamed (the message names ``path``).
    ValueError
        If ``mode`` is neither ``"w"`` nor ``"wb"``.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode: expected 'w' or 'wb', got {mode!r}")
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise ExportError(_message("write", target, exc)) from exc
    tmp = Path(tmp_name)
    try:
        kwargs = {"encoding": encoding, "newline": "\n"} if mode == "w" else {}
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, target)
    except OSError as exc:
        _silent_unlink(tmp)
        raise ExportError(_message("write", target, exc)) from exc
    except BaseException:
        _silent_unlink(tmp)
        raise


def _silent_unlink(path: Path) -> None:
    with contextlib.suppress(OSError):
        path.unlink()


@contextlib.contextmanager
def atomic_bundle(out_dir) -> Iterator[Path]:
    """Stage several output files and move them into ``out_dir`` only if all were written.

    Parameters
    ----------
    out_dir:
        The output folder; created (with parents) when missing.

    Yields
    ------
    pathlib.Path
        A hidden staging folder inside ``out_dir``.  The caller writes its files there (flat,
        no sub-folders needed).  On normal exit every entry is fsynced and moved into
        ``out_dir`` with :func:`os.replace` (replacing same-named files) and the staging folder
        is removed.  On any exception the staging folder is removed, ``out_dir`` keeps its
        previous content (a folder created here is removed again) and the exception propagates.

    Raises
    ------
    ExportError
        If ``out_dir`` cannot be created or written, or a staged file cannot be moved.

    Notes
    -----
    Each move is atomic; the set of moves is not (a failure while moving, which needs the
    file system to fail between two renames in one folder, can leave some files moved).
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ExportError(f"cannot write to folder {str(out)!r}: it is a file, not a folder")
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=_STAGING_PREFIX, dir=out))
    except OSError as exc:
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()  # the folder made just now (only succeeds when empty)
        raise ExportError(_message("write to folder", out, exc)) from exc

    def discard() -> None:
        shutil.rmtree(staging, ignore_errors=True)
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()  # only succeeds when empty

    try:
        yield staging
    except OSError as exc:
        discard()
        raise ExportError(_message("write to folder", out, exc)) from exc
    except BaseException:
        discard()
        raise
    entries = sorted(staging.iterdir())
    try:
        for entry in entries:
            if entry.is_file():
                _fsync_file(entry)
        for entry in entries:
            os.replace(entry, out / entry.name)
        staging.rmdir()
    except OSError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise ExportError(_message("move files into", out, exc)) from exc
