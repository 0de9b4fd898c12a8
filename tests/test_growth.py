"""Growth schedules: stage values of the paper's linear growth and the reference."""
import pytest

from morphdev.config import ConfigError
from morphdev.plugins import get_registry


def schedule(name, **cfg):
    return get_registry().build("growth", name, cfg, prefix="growth")


@pytest.mark.parametrize("until", [20, 40, 60, 80, 100, 120])
def test_linear_stage_is_min_g_over_until(until):
    s = schedule("linear", until=until)
    for g in range(300):
        assert s.stage(g) == pytest.approx(min(g / until, 1.0), abs=0)
    assert s.stage(0) == 0.0 and s.stage(until) == 1.0 and s.ends_at() == until


def test_until_zero_and_none_are_the_reference():
    for s in (schedule("linear", until=0), schedule("none")):
        assert [s.stage(g) for g in range(10)] == [1.0] * 10


def test_negative_until_is_refused():
    with pytest.raises(ConfigError, match=r"growth.until=-5: must be >= 0"):
        schedule("linear", until=-5)
