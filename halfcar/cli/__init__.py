"""The ``halfcar`` command: the parser and exit codes (:mod:`.main`), the
commands (:mod:`.commands`), the one validation they share (:mod:`.preflight`),
clean stops on signals (:mod:`.signals`), the progress line (:mod:`.progress`)
and ``sweep --dask`` (:mod:`.cluster`)."""

from halfcar.cli.main import main

__all__ = ["main"]
