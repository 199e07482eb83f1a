"""The paper's figures, reproduced: figure 2 (the engine), figure 3 (the fit) and figure 5
(a tonic change while the model plays); and the plot of a controlled take.

Each ``figureN`` function computes what it shows, writes PNG files atomically and
returns the measured figures with the paths written. They need matplotlib
(``cpgmotion[plots]``).
"""

from ..extras import needs

with needs("plots", "the figures"):
    from .figure2 import TRANSIENT, Figure2, figure2
    from .figure3 import Figure3, figure3
    from .figure5 import Figure5, figure5
    from .take import TakePlot, take_plot

__all__ = ["TRANSIENT", "Figure2", "Figure3", "Figure5", "TakePlot", "figure2", "figure3", "figure5", "take_plot"]
