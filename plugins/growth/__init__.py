"""Growth schedules: ``none`` (the reference), ``linear`` (the paper's leg growth), and
``step``, ``sigmoid``, ``onset``, ``constant``. A schedule gives the stage; what grows is the morphology's
business (the legged family: leg length, or range of motion / torque with ``morph.grows``)."""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .constant import ConstantConfig, ConstantGrowth
from .linear import LinearConfig, LinearGrowth
from .none import NoGrowth, NoGrowthConfig
from .onset import OnsetConfig, OnsetGrowth
from .sigmoid import SigmoidConfig, SigmoidGrowth
from .step import StepConfig, StepGrowth


@hookimpl
def morphdev_register(registry):
    registry.add("growth", "none", NoGrowth, config=NoGrowthConfig)
    registry.add("growth", "linear", LinearGrowth, config=LinearConfig)
    registry.add("growth", "step", StepGrowth, config=StepConfig)
    registry.add("growth", "sigmoid", SigmoidGrowth, config=SigmoidConfig)
    registry.add("growth", "onset", OnsetGrowth, config=OnsetConfig)
    registry.add("growth", "constant", ConstantGrowth, config=ConstantConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
