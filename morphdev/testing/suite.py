"""The conformance suite as a pytest test class, for built-in and third-party backends.

A backend author writes one test module::

    from morphdev.testing.suite import ConformanceSuite

    class TestMyBackend(ConformanceSuite):
        simulator = "mybackend"          # the name the plugin registers
        simulator_config = {}            # optional: the sim section to build it with

Each ``test_*`` runs one check of :mod:`morphdev.testing.conformance`; a check the backend
cannot run (engine not importable, not implemented, optional method missing) is skipped
with the reason. To run it over several backends, override the ``simulator_name`` fixture
with ``params=[...]`` (tests/conformance/test_conformance.py does so over the registry).
"""
from __future__ import annotations

import pytest

from . import conformance as c


def _run(check, name: str, config: dict) -> dict:
    try:
        return check(name, config)
    except c.SkipCheck as err:
        pytest.skip(str(err))


class ConformanceSuite:
    """Subclass as ``Test...`` and set ``simulator`` (and optionally ``simulator_config``)."""

    simulator: str = ""
    simulator_config: dict = {}

    @pytest.fixture
    def simulator_name(self) -> str:
        if not self.simulator:
            pytest.skip("set ConformanceSuite.simulator to a registered simulator name")
        return self.simulator

    def test_total_mass(self, simulator_name):
        _run(c.check_total_mass, simulator_name, self.simulator_config)

    def test_standing_height(self, simulator_name):
        _run(c.check_standing_height, simulator_name, self.simulator_config)

    def test_prismatic_holds(self, simulator_name):
        _run(c.check_prismatic_holds, simulator_name, self.simulator_config)

    def test_joint_ranges(self, simulator_name):
        _run(c.check_joint_ranges, simulator_name, self.simulator_config)

    def test_step_response(self, simulator_name):
        _run(c.check_step_response, simulator_name, self.simulator_config)

    def test_effort_caps(self, simulator_name):
        _run(c.check_effort_caps, simulator_name, self.simulator_config)

    def test_determinism(self, simulator_name):
        _run(c.check_determinism, simulator_name, self.simulator_config)

    def test_random_controls(self, simulator_name):
        _run(c.check_random_controls, simulator_name, self.simulator_config)

    def test_forward_gait(self, simulator_name):
        _run(c.check_forward_gait, simulator_name, self.simulator_config)

    def test_blowup_flagged(self, simulator_name):
        _run(c.check_blowup_flagged, simulator_name, self.simulator_config)

    def test_policy_matches_batch(self, simulator_name):
        _run(c.check_policy_matches_batch, simulator_name, self.simulator_config)

    def test_root_path(self, simulator_name):
        _run(c.check_root_path, simulator_name, self.simulator_config)

    def test_servo_step_revolute(self, simulator_name):
        _run(c.check_servo_step_revolute, simulator_name, self.simulator_config)

    def test_servo_step_prismatic(self, simulator_name):
        _run(c.check_servo_step_prismatic, simulator_name, self.simulator_config)

    def test_servo_sag(self, simulator_name):
        _run(c.check_servo_sag, simulator_name, self.simulator_config)

    def test_growth_ramp(self, simulator_name):
        _run(c.check_growth_ramp, simulator_name, self.simulator_config)

    def test_growth_plans(self, simulator_name):
        _run(c.check_growth_plans, simulator_name, self.simulator_config)
