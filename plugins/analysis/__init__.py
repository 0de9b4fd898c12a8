"""morphdev plugin: analysis. The paper's analyzer (``python -m morphdev.analyze <sweep dir>``) and the
conditions analyzer of a development study (``--analyzer conditions``).

Importing this module is cheap: scipy and matplotlib load only when an analysis runs.
"""
from __future__ import annotations

from morphdev import hookimpl

from .analyzer import PaperAnalyzer
from .conditions import ConditionsAnalyzer, ConditionsConfig
from .config import PaperAnalyzerConfig


@hookimpl
def morphdev_register(registry):
    registry.add("analyzer", "paper", PaperAnalyzer, config=PaperAnalyzerConfig)
    registry.add("analyzer", "conditions", ConditionsAnalyzer, config=ConditionsConfig)
