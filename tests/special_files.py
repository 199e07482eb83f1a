"""Special files for the hostile-input tests, made in a test's own folder (never the real
/dev): character devices (root only; a skip elsewhere) and FIFOs."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest


def char_device(path: Path, minor: int) -> Path:
    """A character device (1, minor) at ``path``: 3 is null, 5 is zero, 7 is full."""
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, os.makedev(1, minor))
    except PermissionError:
        pytest.skip("making a character device needs root (CAP_MKNOD)")
    return path


def fifo(path: Path) -> Path:
    """A FIFO at ``path``."""
    os.mkfifo(path)
    return path
