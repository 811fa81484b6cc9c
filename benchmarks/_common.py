"""Shared helpers of the benchmark scripts (timing, memory, machine facts)."""

from __future__ import annotations

import os
import platform
import statistics


def rss_mb() -> float:
    """Resident set size of this process in MiB (Linux /proc)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def machine_line() -> str:
    return (
        f"machine: {platform.machine()}, {os.cpu_count()} cores, python {platform.python_version()}"
    )


def median(values) -> float:
    return statistics.median(values)
