"""The conformance suite over every registered simulator (issue 3): real simulations only.

A backend whose engine cannot be imported, or that is not implemented yet, is skipped with
the reason; so is a check needing an optional method (``probe_joint``, ``model_mass``) the
backend does not provide.
"""
from __future__ import annotations

import pytest

from morphdev.registry import get_registry
from morphdev.testing.suite import ConformanceSuite

SIMULATORS = get_registry().names("simulator")


class TestConformance(ConformanceSuite):
    @pytest.fixture(params=SIMULATORS)
    def simulator_name(self, request) -> str:
        return request.param
