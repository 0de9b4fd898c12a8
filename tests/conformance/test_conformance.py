"""The conformance suite over every registered simulator (issue 3): real simulations only.

A backend whose engine cannot be imported, or that is not implemented yet, is skipped with
the reason; so is a check needing an optional method (``probe_joint``, ``model_mass``) the
backend does not provide. A plugin that failed to load shows up as a skipped parameter
``unloaded:<plugin>`` (it may have held a simulator), so a broken backend is never silently
left out.
"""
from __future__ import annotations

import pytest

from morphdev.registry import get_registry
from morphdev.testing.suite import ConformanceSuite

_REGISTRY = get_registry()
SIMULATORS = _REGISTRY.names("simulator")
UNLOADED = [f"unloaded:{plugin}" for plugin in sorted(_REGISTRY.failed)]


class TestConformance(ConformanceSuite):
    @pytest.fixture(params=SIMULATORS + UNLOADED)
    def simulator_name(self, request) -> str:
        if request.param.startswith("unloaded:"):
            plugin = request.param.split(":", 1)[1]
            pytest.skip(f"plugin {plugin!r} failed to load: {_REGISTRY.failed[plugin]}")
        return request.param
