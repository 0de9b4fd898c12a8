"""Helpers for testing backends: the conformance checks every simulator must pass.

- :mod:`morphdev.testing.conformance`: plain check functions ``check_*(simulator_name)``
  (no pytest, no engine imported), ``run_all(name)`` and the tolerances they assert.
- :mod:`morphdev.testing.suite`: ``ConformanceSuite``, a pytest test class to subclass.
- :mod:`morphdev.testing.kinematics`: joint positions recovered from any Trajectory.
- :mod:`morphdev.testing.gaits`: fixed gaits for the legged family (``trot``).

See docs/backends.md, "Conformance suite".
"""
from .conformance import CHECKS, ConformanceError, SkipCheck, run_all

__all__ = ["CHECKS", "ConformanceError", "SkipCheck", "run_all"]
