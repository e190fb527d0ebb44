"""The MDL compiler: source text → parse (AST) → analyze → ``Program`` (the operation list).

Input: an MDL script (text or a file), where to find its mesh files, the safety limits.
Knows: nothing itself; it strings the stages together and guarantees that whatever the input,
the only exception that leaves is ``CompileError`` (holding every diagnostic and the source).
Output: ``Program`` with its warnings; ``tokenize``/``format_tokens`` for ``moviola tokens``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from moviola.compiler.analyzer import Places, analyze
from moviola.compiler.parser import TokenInfo, format_tokens, parse
from moviola.compiler.parser import tokenize as _tokenize
from moviola.diagnostics import CompileError, Diagnostic, Severity, Span
from moviola.program.ops import Program
from moviola.settings import Limits

__all__ = ["CompileError", "TokenInfo", "compile_file", "compile_source", "format_tokens",
           "tokenize"]


def compile_source(text: str, filename: str = "<string>", *, script_dir: Path | None = None,
                   cwd: Path | None = None, max_frames: int = Limits.max_frames,
                   max_pixels: int = Limits.max_pixels) -> Program:
    """Compile MDL ``text``; raises CompileError carrying every error (and warning)."""
    try:
        script = parse(text, filename)
        places = Places(script_dir, cwd if cwd is not None else Path.cwd(), max_frames,
                        max_pixels)
        program = analyze(script, places)
    except CompileError as err:
        err.sources.setdefault(filename, text)
        raise
    except RecursionError as err:  # belt and braces: no stage recurses on input size
        raise _internal(filename, text, err) from err
    source_path = None if filename == "<string>" else filename
    return Program(**{**_fields(program), "source_path": source_path})


def compile_file(path: str | Path, **kw: Any) -> Program:
    """Read and compile a script file (UTF-8); its folder is where meshes are looked up first."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise CompileError([Diagnostic(Severity.ERROR, f"cannot read {path}: {reason}")]) from err
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise CompileError([_not_utf8(path, data, err.start)]) from err
    kw.setdefault("script_dir", path.resolve().parent)
    return compile_source(text, str(path), **kw)


def tokenize(text: str, filename: str = "<string>") -> list[TokenInfo]:
    """Every token of ``text`` as the parser's lexer sees it (for ``moviola tokens``)."""
    return _tokenize(text, filename)


def _fields(program: Program) -> dict[str, Any]:
    return {name: getattr(program, name) for name in program.__dataclass_fields__}


def _not_utf8(path: Path, data: bytes, offset: int) -> Diagnostic:
    """The first byte that is not UTF-8, as file:line:col (the column counts characters)."""
    line_start = data.rfind(b"\n", 0, offset) + 1
    line = data.count(b"\n", 0, offset) + 1
    col = len(data[line_start:offset].decode("utf-8", errors="replace")) + 1
    span = Span(str(path), line, col, line, col + 1)
    return Diagnostic(Severity.ERROR, f"the file is not UTF-8 text (byte 0x{data[offset]:02x} "
                      f"at offset {offset})", span, hint="save the script as UTF-8")


def _internal(filename: str, text: str, err: BaseException) -> CompileError:
    diag = Diagnostic(Severity.ERROR, f"the script is too deeply structured to compile ({err})")
    return CompileError([diag], {filename: text})
