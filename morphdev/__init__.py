"""morphdev: morphological-development studies in evolutionary robotics.

The core holds the interfaces (Morphology, GrowthSchedule, Simulator, Learner, Evaluator,
Analyzer), the generation loop, the plugin registry and run storage. It imports no physics
engine and no learning library; those live in plugins.
"""
from .hookspecs import hookimpl

__version__ = "0.1.0"

__all__ = ["hookimpl", "__version__"]
