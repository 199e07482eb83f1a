"""The paper's figures, reproduced: figure 2 (the engine) and figure 3 (the fit).

Each ``figureN`` function computes what it shows, writes PNG files atomically and
returns the measured figures with the paths written.
"""

from .figure2 import TRANSIENT, Figure2, figure2
from .figure3 import Figure3, figure3

__all__ = ["TRANSIENT", "Figure2", "Figure3", "figure2", "figure3"]
