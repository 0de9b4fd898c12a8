"""The Analyzer interface: turns finished runs into figures, tables and tests."""
from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any


class Analyzer(ABC):
    """Constructed as ``cls(config)``."""

    def __init__(self, config: Any):
        self.config = config

    @abstractmethod
    def analyze(self, sweep_dir: Path, out_dir: Path) -> list[Path]:
        """Read every run under ``sweep_dir``, write results to ``out_dir``, return the files."""
