"""The optional dependencies (pyproject.toml's extras): fitting and playing need neither.

- ``cpgmotion[plots]``: matplotlib, for the figures (``cpgmotion figure``, ``cpgmotion demo``);
- ``cpgmotion[eval]``: scipy and matplotlib, for the evaluation, its baselines and metrics
  and the paper's optimisers (``fit --method ga|simplex|anneal``, ``compare-optimisers``).

Each module that needs one imports it inside :func:`needs`, so a missing package raises
:class:`MissingExtra` with a one-line message naming the extra to install.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

#: Each extra's top-level packages.
EXTRAS = {"plots": ("matplotlib",), "eval": ("scipy", "matplotlib")}


class MissingExtra(ModuleNotFoundError):
    """A package of an extra is not installed; the message names the extra (``name``:
    the package)."""


@contextmanager
def needs(extra: str, what: str) -> Iterator[None]:
    """Turns an import in the body that fails for a package of ``extra`` into
    :class:`MissingExtra` (``what`` names the feature in its message; of nested ones, the
    outermost's); other import errors pass unchanged."""
    try:
        yield
    except ModuleNotFoundError as exc:
        package = (exc.name or "").partition(".")[0]
        if package not in EXTRAS[extra]:
            raise
        raise MissingExtra(
            f"{package} is not installed (needed by {what}): pip install 'cpgmotion[{extra}]'", name=package
        ) from exc
