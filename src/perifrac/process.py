"""What perifrac sets and reads of the process it runs in: the CLI's environment defaults, the
peak memory and the memory available.

``import perifrac`` changes nothing in the environment. The ``perifrac`` command owns its
process and sets :data:`CLI_ENVIRONMENT` there before any parallel loop starts; a Python
caller who wants the same may set these variables before starting Python.
"""

from __future__ import annotations

import os
import sys
from collections.abc import MutableMapping

#: environment defaults of the ``perifrac`` command, kept where the user set them already.
#: The OpenMP runtime behind Numba's threading layer spins idle threads by default; on a
#: loaded or shared machine that costs 20x on small models (measured: 2.1 s against 0.12 s for
#: 2000 steps of a 200-particle plate, 2 cores, one busy). Passive waiting keeps it robust.
CLI_ENVIRONMENT = {"OMP_WAIT_POLICY": "PASSIVE"}

#: bytes per unit of ``ru_maxrss``: KiB on Linux and the BSDs, bytes on macOS (getrusage(2))
_MAXRSS_UNIT = {"darwin": 1}
_KIB = 1024
_MIB = 1024 * 1024


def apply_cli_environment(environ: MutableMapping[str, str] | None = None) -> None:
    """Set :data:`CLI_ENVIRONMENT` in ``environ`` (default: ``os.environ``) where unset.

    Only for a process perifrac owns (the command line): the OpenMP runtime reads these when
    it starts, at the first parallel loop, so this must run before that.
    """
    env = os.environ if environ is None else environ
    for key, value in CLI_ENVIRONMENT.items():
        env.setdefault(key, value)


def peak_rss_mb() -> float | None:
    """The process's peak resident memory so far, MiB; None where the platform has no
    ``resource`` module (Windows)."""
    try:
        import resource
    except ImportError:
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak * _MAXRSS_UNIT.get(sys.platform, _KIB) / _MIB


def available_memory() -> int:
    """Memory available to a new allocation, bytes (MemAvailable, else physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
