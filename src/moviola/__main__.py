"""``python -m moviola``: the same as the ``moviola`` command."""

from moviola.cli import run

run()
