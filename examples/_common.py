"""What every example shares: its command line (a clip, an output folder) and how it
fails (one line, exit code 2, no traceback).

Not an example itself: the scripts beside it import it.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Callable

from cpgmotion import CpgmotionError, Motion, read_bvh
from cpgmotion._native import synthetic_walk


def arguments(description: str, add: Callable[[argparse.ArgumentParser], None] | None = None) -> argparse.Namespace:
    """Parses ``[CLIP] [--out DIR]`` (and whatever ``add`` adds to the parser)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "clip", nargs="?", type=Path, help="a BVH clip of a cyclic motion (default: the embedded synthetic walk)"
    )
    parser.add_argument("--out", type=Path, default=Path("out/examples"), help="folder for what the example writes")
    if add is not None:
        add(parser)
    return parser.parse_args()


def load_clip(clip: Path | None) -> Motion:
    """The clip at ``clip``, or the project's own seeded walk (6 strides of 1.1 s at 120 fps)."""
    return synthetic_walk() if clip is None else read_bvh(str(clip))


def output_folder(out: Path) -> Path:
    """``out``, created if missing."""
    out.mkdir(parents=True, exist_ok=True)
    return out


def run(main: Callable[[], None]) -> None:
    """Runs ``main``; a refused input or a failed write ends in one line and exit code 2."""
    try:
        main()
    except (CpgmotionError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
