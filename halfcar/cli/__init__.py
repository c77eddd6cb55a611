"""The ``halfcar`` command: the parser and exit codes (:mod:`.main`), the
commands (:mod:`.commands`) and the one validation they share (:mod:`.preflight`)."""

from halfcar.cli.main import main

__all__ = ["main"]
