"""The conformance suite over every registered simulator: real simulations only.

A backend whose engine cannot be imported, or that is not implemented yet, is skipped with
the reason; so is a check needing an optional method (``probe_joint``, ``model_mass``) the
backend does not provide. A plugin that failed to load shows up as a skipped parameter
``unloaded:<plugin>`` (it may have held a simulator), so a broken backend is never silently
left out.
"""
from __future__ import annotations

import pytest

from morphdev.plugins import get_registry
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

    # The suite's checks that simulate the most, marked slow for this repository's fast subset
    # (``pytest -m "not slow"``); the checks themselves are the suite's.
    @pytest.mark.slow
    def test_random_controls(self, simulator_name):
        super().test_random_controls(simulator_name)

    @pytest.mark.slow
    def test_determinism(self, simulator_name):
        super().test_determinism(simulator_name)

    @pytest.mark.slow
    def test_servo_sag(self, simulator_name):
        super().test_servo_sag(simulator_name)

    @pytest.mark.slow
    def test_forward_gait(self, simulator_name):
        super().test_forward_gait(simulator_name)
