"""A model's outputs in two processes: the OpenCascade half (the sewn shell, the STEP solid and
surface, and the developability, which OCCT measures on the faces) in a forked child, the rest
(the flat pattern, DXF, SVG, FOLD, preview and the other metrics) in the calling process at the
same time.

The halves share nothing but the model, which the child inherits from the fork, and the staging
folder both write into; the child sends back what the report needs (its steps' names as they
start, their wall times, what the report takes from them, or the error it raised) through a
pipe.  A fork is safe here only while the calling process has not loaded OpenCascade (whose
thread pool would not survive it), so :func:`can_fork` also asks that; the child loads it
itself.  A child's caches (the model's faces, shell and solid) stay in the child.
"""

from __future__ import annotations

import os
import signal
import sys

from ..errors import ExportError

def can_fork() -> bool:
    """Whether :class:`ForkedHalf` can run here: a system with ``fork`` and more than one CPU,
    and OpenCascade not loaded yet."""
    return hasattr(os, "fork") and (os.cpu_count() or 1) > 1 and "OCP" not in sys.modules


def spare_cpu() -> bool:
    """Whether a CPU is idle: the last minute's load average at most the CPUs less one (with
    none idle, two processes only take turns, and the fork costs a little more CPU)."""
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):         # pragma: no cover - no load average here
        return True
    return load <= (os.cpu_count() or 1) - 1


def resolve_jobs(jobs) -> int:
    """``jobs`` (1, 2 or ``"auto"``: 2 where :func:`can_fork` and a CPU is idle, :func:`spare_cpu`)
    as the number of processes that will write: 2 only where a fork is possible."""
    if jobs == "auto":
        return 2 if can_fork() and spare_cpu() else 1
    if jobs not in (1, 2):
        from ..errors import InputError

        raise InputError(f"jobs: expected 1, 2 or 'auto', got {jobs!r}")
    return 2 if jobs == 2 and can_fork() else 1


class ForkedHalf:
    """``work(step)`` run in a forked child, where ``step(label, fn)`` runs ``fn()`` and sends
    ``label`` before it and its wall time after it; ``work`` returns a picklable value.

    :meth:`poll` hands the labels the child has started so far to ``progress``; :meth:`result`
    waits for the child and returns ``(value, timings)`` or raises what the child raised.  Used as
    a context manager, a child still running when the block fails is killed and reaped before
    the failure goes on (so it writes nothing into a staging folder being removed)."""

    def __init__(self, work, progress=None):
        from multiprocessing.connection import Pipe

        self.progress = progress
        self.timings: dict = {}
        self.reader, writer = Pipe(duplex=False)
        for stream in (sys.stdout, sys.stderr):       # nothing buffered is written twice
            stream.flush()
        try:
            self.pid = os.fork()
        except OSError as exc:
            self.reader.close()
            writer.close()
            raise ExportError(f"cannot start the process that writes the STEP files ({exc.strerror or exc}); "
                              "write in one process (jobs=1, --jobs 1)") from exc
        if self.pid == 0:                               # the child: run, report, leave
            self.reader.close()
            os._exit(_child(work, writer))
        writer.close()
        self.done = False

    def poll(self) -> None:
        """Pass on the child's messages that have arrived (its step labels, to ``progress``)."""
        while not self.done and self.reader.poll():
            self._take(self.reader.recv())

    def _take(self, message):
        kind, *rest = message
        if kind == "start":
            if self.progress:
                self.progress(rest[0])
        elif kind == "time":
            self.timings[rest[0]] = rest[1]
        else:
            self.done, self.outcome = True, (kind, rest[0])

    def result(self):
        """Wait for the child: ``(value, timings)``; what the child raised is raised here."""
        try:
            while not self.done:
                self._take(self.reader.recv())
        except EOFError:
            self.done, self.outcome = True, ("error", ExportError(
                "the process writing the STEP files ended without a result"))
        finally:
            self._reap()
        kind, value = self.outcome
        if kind == "error":
            raise value
        return value, self.timings

    def _reap(self) -> None:
        if self.pid:
            os.waitpid(self.pid, 0)
            self.pid = 0
            self.reader.close()

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if self.pid:                                    # the block failed before result()
            try:
                os.kill(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self._reap()
        return False


def _child(work, writer) -> int:
    """Run ``work`` in the child and send its messages; the exit status."""
    import time

    def step(label, fn):
        writer.send(("start", label))
        t0 = time.perf_counter()
        out = fn()
        writer.send(("time", label, time.perf_counter() - t0))
        return out

    try:
        try:
            message = ("value", work(step))
        except BaseException as exc:            # noqa: BLE001 (sent to the parent, raised there)
            message = ("error", exc)
        try:
            writer.send(message)
        except Exception as exc:                # an unpicklable value or error: its text
            text = message[1] if message[0] == "error" else exc
            writer.send(("error", ExportError(f"{type(text).__name__}: {text}")))
        writer.close()
        return 0
    except BaseException:                       # the pipe itself failed: the parent sees EOF
        return 1
    finally:
        sys.stdout.flush()
        sys.stderr.flush()


