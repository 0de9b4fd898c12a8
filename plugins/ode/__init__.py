"""morphdev plugin: the ODE backend (``sim=ode``), the authors' own engine with V-REP's settings.

Importing this package loads no ODE: the registered factory loads the system's ``libode``
(ctypes, :mod:`.binding`) when a simulator is built, and without it raises one line saying
what to install; the plugin registers either way.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .config import OdeConfig

__all__ = ["OdeConfig", "OdeSimulator", "ode_simulator"]


def ode_simulator(config: OdeConfig | None = None, episode=None):
    """Build an :class:`~morphdev_plugins.ode.simulator.OdeSimulator`: ODE 0.16 with V-REP's settings.

    It loads the system's libode; without it, it raises
    :class:`~morphdev_plugins.ode.binding.OdeMissing`, one line saying what to install.
    """
    from .simulator import OdeSimulator

    return OdeSimulator(config, episode)


# Evaluators ask the factory before building: one episode at a time in Python (worker
# processes give the parallelism) ...
ode_simulator.native_batch = False
# ... and the core whether growth joints move within an episode (development=lifetime).
ode_simulator.lifetime_growth = True
# ... and whether it reports the root's path, which episode.fall is judged on.
ode_simulator.reports_root_path = True


def __getattr__(name: str):
    # `from morphdev_plugins.ode import OdeSimulator` works, lazily (simulator.py imports no
    # ODE either; the library is loaded when a simulator is built).
    if name == "OdeSimulator":
        from .simulator import OdeSimulator

        return OdeSimulator
    raise AttributeError(name)


@hookimpl
def morphdev_register(registry):
    registry.add("simulator", "ode", ode_simulator, config=OdeConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/<group>/<option>.yaml beside this module, as a third-party plugin ships its options
    return [str(Path(__file__).resolve().parent / "conf")]
