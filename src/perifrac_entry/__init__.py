"""The ``perifrac`` command's entry point: SIGINT handled before ``import perifrac``.

``import perifrac`` loads numpy, scipy, Numba and the kernels (about a second); under
Python's own handler a SIGINT then ends in a KeyboardInterrupt traceback. This module lies
outside the ``perifrac`` package, so that importing it runs nothing of perifrac's: it
installs the handler first, then imports the command (:func:`perifrac.cli.main`, which keeps
SIGINT handled from there on).
"""

from __future__ import annotations

import os
import signal
import sys

#: the shell's convention for SIGINT (as perifrac.cli's EXIT_INTERRUPTED)
EXIT_INTERRUPTED = 130


def _stop(signum, frame) -> None:
    """A SIGINT during the imports: the one line, and exit now with :data:`EXIT_INTERRUPTED`.

    Nothing is written before ``perifrac.cli.main`` runs, so there is nothing to clean up,
    and the process ends here rather than by a KeyboardInterrupt: one raised inside an
    import can land in a finaliser or a C extension's initialisation, where Python prints
    "Exception ignored in ..." and the import goes on."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        sys.stderr.write("perifrac: stopped by a signal\n")
        sys.stderr.flush()
    finally:
        os._exit(EXIT_INTERRUPTED)


def main() -> int:
    """The ``perifrac`` command; returns its exit status."""
    signal.signal(signal.SIGINT, _stop)
    try:
        from perifrac.cli import main as command

        return command()  # it handles its own signals from its first line
    except KeyboardInterrupt:
        print("perifrac: stopped by a signal", file=sys.stderr)
        return EXIT_INTERRUPTED
