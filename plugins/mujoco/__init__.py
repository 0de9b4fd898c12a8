"""The MuJoCo backend (``sim=mujoco``), on the headless ``mujoco-core`` engine.

Importing this package does not import mujoco: the registered factory imports
:mod:`morphdev_plugins.mujoco.simulator` when a simulator is built, so listing plugins and
starting the CLI stay fast.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import EXPORT_FORMATS, MujocoConfig


def mujoco_simulator(config: MujocoConfig | None = None, episode=None):
    """Build a :class:`~morphdev_plugins.mujoco.simulator.MujocoSimulator` (imports mujoco)."""
    from .simulator import MujocoSimulator

    return MujocoSimulator(config, episode)


# Evaluators may ask the factory before building: the batch path is native (mujoco.rollout).
mujoco_simulator.native_batch = True
# ... and the core whether it moves growth joints within an episode (development=lifetime).
mujoco_simulator.lifetime_growth = True
# ... and whether it reports the links' ground contacts (a duty-factor descriptor reads them).
mujoco_simulator.reports_contacts = True
# ... and python -m morphdev.export which formats it writes.
mujoco_simulator.export_formats = EXPORT_FORMATS
# ... and whether it reports the root's path, which episode.fall is judged on.
mujoco_simulator.reports_root_path = True


def __getattr__(name: str):
    # `from morphdev_plugins.mujoco import MujocoSimulator` works, lazily.
    if name == "MujocoSimulator":
        from .simulator import MujocoSimulator

        return MujocoSimulator
    raise AttributeError(name)


@hookimpl
def morphdev_register(registry):
    registry.add("simulator", "mujoco", mujoco_simulator, config=MujocoConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
