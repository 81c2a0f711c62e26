"""STEP files through OCCT: reading the faces of a file, writing a checked shape atomically."""

from __future__ import annotations

import contextlib
import os
import tempfile

from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Reader, STEPControl_Writer
from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID

from ..atomic import default_file_mode
from ..errors import ExportError, FileFormatError
from .common import _check_report, _sub_shapes, _ts, is_valid

# -------------------------------------------------------------------------------------- STEP
@contextlib.contextmanager
def _failure_messages():
    """Collect OCCT's failure messages (the STEP parser's syntax errors, which it would print on
    stdout) into the yielded list, filled when the block ends: one cleaned line per message."""
    from OCP.Message import Message, Message_Gravity, Message_PrinterOStream

    messages: list[str] = []
    try:
        fd, log = tempfile.mkstemp(prefix="nurbsfold-occt-", suffix=".log")
        os.close(fd)
    except OSError:                 # no temporary folder: OCCT prints as it always does
        yield messages
        return
    messenger = Message.DefaultMessenger_s()
    saved = list(messenger.Printers())
    printer = Message_PrinterOStream(log, False)
    printer.SetTraceLevel(Message_Gravity.Message_Fail)
    for other in saved:
        messenger.RemovePrinter(other)
    messenger.AddPrinter(printer)
    try:
        yield messages
    finally:
        messenger.RemovePrinter(printer)
        del printer                 # closes (and flushes) the log file
        for other in saved:
            messenger.AddPrinter(other)
        try:
            with open(log, encoding="utf-8", errors="replace") as fh:
                text = fh.read()
            os.remove(log)
        except OSError:
            text = ""
        for line in text.splitlines():
            line = line.replace("****", "").replace("ERR StepFile :", "").replace("Undefined Parsing:", "")
            if line.strip():
                messages.append(" ".join(line.split()))


def read_step_faces(path) -> list:
    """All faces of a STEP file, as OCCT ``TopoDS_Face`` objects (in the file's order).

    Raises
    ------
    FileFormatError
        If the file is missing, unreadable or broken, has no faces, or contains solids.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise FileFormatError(f"{path}: is a folder, not a STEP file")
    if not os.path.isfile(path):
        raise FileFormatError(f"{path}: no such file")
    reader = STEPControl_Reader()
    with _failure_messages() as messages:
        status = reader.ReadFile(path)
    if status != IFSelect_RetDone:
        detail = f" ({messages[0]})" if messages else ""
        raise FileFormatError(f"{path}: not a readable STEP file{detail}")
    if reader.TransferRoots() == 0:
        raise FileFormatError(f"{path}: the STEP file holds no transferable geometry")
    shape = reader.OneShape()
    solids = _sub_shapes(shape, TopAbs_SOLID)
    if solids:
        raise FileFormatError(f"{path}: contains {len(solids)} solid(s); nurbsfold folds sheets: "
                              "export the faces/shell only")
    faces = _sub_shapes(shape, TopAbs_FACE)
    if not faces:
        raise FileFormatError(f"{path}: contains no faces")
    return faces


def write_step(shape, path, *, check: bool = True) -> None:
    """Write ``shape`` to a STEP file (units mm), atomically.

    The shape is checked with BRepCheck first (unless ``check=False``); it is written to a
    temporary file in the target folder and moved into place, so a failure leaves no file.

    Raises
    ------
    ExportError
        If the shape is invalid, the folder does not exist, or OCCT fails to write.
    """
    path = os.fspath(path)
    shape = _ts(shape)
    if check and not is_valid(shape):
        raise ExportError(f"{path}: refusing to write an invalid shape ({_check_report(shape)})")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ExportError(f"{path}: the folder {folder} does not exist")
    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    if writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone:
        raise ExportError(f"{path}: OCCT could not translate the shape to STEP")
    write_step_atomically(writer, path)


def write_step_atomically(writer, path, postprocess=None) -> None:
    """Let an OCCT STEP ``writer`` (translated already) write to a temporary file in the folder
    of ``path`` and move it into place; a failure leaves no file (:class:`ExportError`).
    ``postprocess(text) -> text`` rewrites the file's text before it is moved."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ExportError(f"{path}: the folder {folder} does not exist")
    fd, tmp = tempfile.mkstemp(suffix=".step.tmp", dir=folder)
    os.close(fd)
    try:
        if writer.Write(tmp) != IFSelect_RetDone:
            raise ExportError(f"{path}: OCCT failed to write the STEP file")
        if postprocess is not None:
            with open(tmp, encoding="latin-1") as fh:
                text = postprocess(fh.read())
            with open(tmp, "w", encoding="latin-1", newline="") as fh:
                fh.write(text)
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
