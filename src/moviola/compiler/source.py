"""A script file's text: its bytes read and decoded, or the reason they cannot be.

Input: a path.
Knows: that scripts are UTF-8 (a byte-order mark is allowed and is no part of the script), and
how to show a line that is not: its bytes that are no UTF-8 escaped (``caf\\xe9``), so the line
can be printed under the message with the caret under the first of them.
Output: the text; or ``CompileError`` with one diagnostic (the file cannot be read, or is not
UTF-8 text: file, line, column, the line as it can be shown).
"""

from __future__ import annotations

from pathlib import Path

from moviola.diagnostics import CompileError, Diagnostic, Severity, Span

# Editors on Windows start UTF-8 files with a byte-order mark; it is not part of the script.
BOM = "\ufeff"


def read_script(path: str | Path) -> str:
    """The text of the script at ``path`` (its byte-order mark removed)."""
    path = Path(path)
    if path.exists() and not path.is_file() and not path.is_dir():  # read_bytes would not end
        raise CompileError([Diagnostic(Severity.ERROR, f"cannot read {path}: not a regular "
                                       "file (a device or a pipe)")])
    try:
        data = path.read_bytes()
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise CompileError([Diagnostic(Severity.ERROR, f"cannot read {path}: {reason}")]) from err
    try:
        return data.decode("utf-8").removeprefix(BOM)
    except UnicodeDecodeError as err:
        shown = data.decode("utf-8", errors="backslashreplace").removeprefix(BOM)
        raise CompileError([not_utf8(str(path), data, err.start)],
                           {str(path): shown.replace("\r\n", "\n")}) from err


def not_utf8(filename: str, data: bytes, offset: int) -> Diagnostic:
    """The first byte of ``data`` that is not UTF-8, at ``offset``, as file:line:col; the
    columns count characters, and a byte that is no UTF-8 as its escape (4 characters), as
    the line is shown (``errors="backslashreplace"``): the caret is under the escape."""
    line_start = data.rfind(b"\n", 0, offset) + 1
    line = data.count(b"\n", 0, offset) + 1
    before = data[line_start:offset].decode("utf-8")  # the bytes before it are UTF-8
    if line == 1:
        before = before.removeprefix(BOM)
    col = len(before) + 1
    span = Span(filename, line, col, line, col + 4)
    return Diagnostic(Severity.ERROR, f"the file is not UTF-8 text (byte 0x{data[offset]:02x} "
                      f"at offset {offset})", span, hint="save the script as UTF-8")
