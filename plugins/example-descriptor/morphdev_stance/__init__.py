"""morphdev plugin ``stance``: the behaviour descriptor ``stance_rate`` (learner/descriptor=stance_rate)."""
from pathlib import Path

from morphdev import hookimpl

from .descriptor import StanceRate, StanceRateConfig


@hookimpl
def morphdev_register(registry):
    registry.add("descriptor", "stance_rate", StanceRate, config=StanceRateConfig)


@hookimpl
def morphdev_config_dirs():
    return [str(Path(__file__).parent / "conf")]
