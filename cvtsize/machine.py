"""What this process may use of the machine.

Functions
---------
cores()   → int   the cores this process may run on (its CPU affinity; the machine's count
                  where the platform has no affinity), at least 1

This module imports nothing of cvtsize.
"""
from __future__ import annotations

import os


def cores() -> int:
    """The cores this process may run on: ``os.sched_getaffinity`` (a container's or a
    ``taskset``'s limit, not the machine's count), else ``os.cpu_count()``; at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):     # no affinity on this platform, or not readable
        return max(1, os.cpu_count() or 1)
