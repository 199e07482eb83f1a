"""Writing output files: atomically (never a half-written file) and in the CLI's formats."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator, Literal

from .engine import Trace


@contextmanager
def atomic_write(path: Path, mode: Literal["w", "wb"] = "w") -> Iterator[IO]:
    """Opens a temporary file beside ``path``; on success it replaces ``path``.

    On any error the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(path)) from exc
    try:
        with os.fdopen(fd, mode, encoding=None if "b" in mode else "utf-8") as fh:
            yield fh
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def write_theta_csv(trace: Trace, out: IO[str]) -> None:
    """Writes ``t,theta_<controller>,...`` then one row per sample.

    Values are written as the shortest text that reads back as the same float64, so a
    reader recovers ``trace.time`` (s) and ``trace.theta`` (rad) exactly.
    """
    out.write(",".join(["t", *(f"theta_{name}" for name in trace.controller_names)]) + "\n")
    for t, row in zip(trace.time.tolist(), trace.theta.tolist()):
        out.write(",".join(map(repr, [t, *row])) + "\n")
