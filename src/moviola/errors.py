"""Moviola's exceptions share one base, so a caller can catch every error it raises on purpose.

Input: nothing. Knows: the base class and the errors of no stage in particular.
Output: ``MoviolaError`` (exported as ``moviola.MoviolaError``), ``RenderError`` and
``MissingExtra`` (an optional part whose packages are not installed, with the one way to say
how to install them: ``install_hint``).
The others derive from it where they are raised: ``CompileError`` (diagnostics), ``MeshError``
(geometry.meshes), ``TextureError`` (geometry.textures), ``StackError``
(geometry.transforms), ``NamingError`` (output.naming), ``EscapeError`` (output.files).
"""

from __future__ import annotations


class MoviolaError(Exception):
    """A problem with what Moviola was given (a script, a file, a setting) or where it runs;
    never a bug of Moviola's own."""


class RenderError(MoviolaError):
    """The render stopped for a reason outside the script: the cluster went away, or a
    frame failed on it as often as it may (the message says which and why)."""


def install_hint(extra: str) -> str:
    """How to install the optional packages of ``extra`` (mp4, serve, cluster), in both forms."""
    return (f"install it: pip install -e '.[{extra}]' in a checkout, or "
            f"pip install 'moviola[{extra}]'")


class MissingExtra(RenderError):
    """What was asked for needs an extra that is not installed: a problem of the set-up,
    not of the script (the CLI's exit 2). ``problem`` says what, ``hint`` how to install it;
    the message is both."""

    def __init__(self, what: str, extra: str, package: str) -> None:
        self.problem = f"{what} needs the {extra} extra ({package} is not installed)"
        self.hint = install_hint(extra)
        super().__init__(f"{self.problem}; {self.hint}")
