"""``python -m moviola``: the same as the ``moviola`` command."""

from moviola.process import run

run()
