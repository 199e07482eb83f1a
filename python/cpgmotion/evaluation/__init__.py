"""The evaluation: cpgmotion against the paper and the baselines on the shared
clips, and the paper's open question (does the conversion suit other cyclic motions?).

- :mod:`.clips`: the catalogue of clips;
- :mod:`.methods`: cpgmotion and the baselines behind one face;
- :mod:`.experiments`: each measurement on one clip and method;
- :mod:`.run`: the whole evaluation, as plain results;
- :mod:`.report` and :mod:`.plots`: docs/benchmarks.md and its figures.
"""

from .run import Evaluation, evaluate

__all__ = ["Evaluation", "evaluate"]
