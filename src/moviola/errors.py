"""Moviola's exceptions share one base, so a caller can catch every error it raises on purpose.

Input: nothing. Knows: the base class and the errors of no stage in particular.
Output: ``MoviolaError`` (exported as ``moviola.MoviolaError``) and ``RenderError``.
The others derive from it where they are raised: ``CompileError`` (diagnostics), ``MeshError``
(geometry.meshes), ``StackError`` (geometry.transforms), ``NamingError`` (output.naming),
``EscapeError`` (output.files).
"""

from __future__ import annotations


class MoviolaError(Exception):
    """A problem with what Moviola was given (a script, a file, a setting) or where it runs;
    never a bug of Moviola's own."""


class RenderError(MoviolaError):
    """The render stopped for a reason outside the script: the cluster went away, or a
    frame failed on it as often as it may (the message says which and why)."""
