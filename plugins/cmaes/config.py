"""Settings of the CMA-ES learner (``learner=cmaes``): every key lives under ``learner.``."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from morphdev.config import ConfigError, bounded


@dataclass
class CmaesConfig:
    """CMA-ES (pycma) over the flat parameter vector of a torch policy."""

    population: int = bounded(50, ge=2, help="candidates per generation (the paper's 50)")
    sigma: float = bounded(0.5, gt=0.0, help="initial CMA-ES step size, in parameter units")
    hidden: list[int] = bounded([16], ge=1, help="hidden layer widths of the MLP; [] for a linear policy")
    activation: str = bounded("tanh", choices=["tanh", "relu", "sigmoid"], help="hidden-layer activation")
    features: str = bounded(
        "inputs", choices=["inputs", "harmonics"],
        help="inputs: the episode's open-loop inputs [sine, bias]; harmonics: those plus sin/cos(h w k)",
    )
    closed_loop: bool = bounded(
        False, help="closed loop: the policy also gets the controlled joints' positions (rad, m) every control step")
    harmonics: int = bounded(3, ge=1, help="number of harmonics h = 1..H for features=harmonics")
    feature_frequency: float = bounded(1.0, gt=0.0, help="w of the harmonic features, rad per control step")
    init: str = bounded("torch", choices=["torch", "zeros"], help="initial mean: torch's default init (seeded) or zeros")
    diagonal: bool = bounded(False, help="separable CMA-ES (diagonal covariance), for large policies")
    blas_threads: int = bounded(1, ge=0, help="OpenBLAS threads for pycma's ask/tell; 0: numpy's default (see blas.py)")
    device: str = bounded("cpu", help='torch device of the policy forward, e.g. "cpu", "cuda", "cuda:1"')
    dtype: str = bounded("float64", choices=["float32", "float64"], help="torch dtype of the policy forward")
    seed: Optional[int] = bounded(None, ge=0, help="learner seed; null: the run's seed")

    def check(self, prefix: str) -> None:
        if self.closed_loop and self.features == "harmonics":
            # harmonics are computed from a whole episode's step index; a closed-loop policy
            # is called one step at a time with the step's input vector alone
            raise ConfigError(f"{prefix}.features=harmonics is open loop only; use {prefix}.features=inputs "
                              f"with {prefix}.closed_loop=true")
        dev = self.device.split(":")[0]
        if dev not in ("cpu", "cuda", "mps", "xpu"):
            raise ConfigError(f"{prefix}.device={self.device}: choose cpu, cuda, cuda:<index>, mps or xpu")
