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

# Checks a backend fails at its default settings for a reason its engine cannot remove, each
# explained in docs/backends.md: (simulator, test) -> reason. Strict: the day one passes, its
# entry must go.
KNOWN_FAILURES = {
    ("ode", "test_servo_step_prismatic"): (
        "QuickStep with V-REP's 100 iterations does not hold servo_rig's 0.1 kg slide 2 m out from the 20 kg "
        "slab (it sags onto the floor and rubs on it), so the approach's last millimetres are solver noise; "
        "the law itself is exact with solver=step or iterations=500 (docs/backends.md, section ODE)"),
}


class TestConformance(ConformanceSuite):
    @pytest.fixture(params=SIMULATORS + UNLOADED)
    def simulator_name(self, request) -> str:
        if request.param.startswith("unloaded:"):
            plugin = request.param.split(":", 1)[1]
            pytest.skip(f"plugin {plugin!r} failed to load: {_REGISTRY.failed[plugin]}")
        reason = KNOWN_FAILURES.get((request.param, request.function.__name__))
        if reason:
            from morphdev.testing.conformance import ConformanceError

            request.applymarker(pytest.mark.xfail(reason=reason, raises=ConformanceError, strict=True))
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
