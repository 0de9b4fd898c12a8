"""morphdev-spider: an example third-party morphdev plugin (a morphology and a growth schedule).

Registered through the entry point ``spider = "morphdev_spider"`` in the group ``morphdev``.
Only morphdev's public core is used: :mod:`morphdev.body`, :mod:`morphdev.config`,
:mod:`morphdev.morphology`, :mod:`morphdev.growth` and :data:`morphdev.hookimpl`.
"""
from __future__ import annotations

from pathlib import Path

from morphdev import hookimpl

from .growth import StaircaseConfig, StaircaseGrowth
from .morphology import SpiderConfig, SpiderMorphology

__version__ = "0.1.0"
CONF_DIR = Path(__file__).resolve().parent / "conf"


@hookimpl
def morphdev_register(registry):
    registry.add("morphology", "spider", SpiderMorphology, config=SpiderConfig)
    registry.add("growth", "staircase", StaircaseGrowth, config=StaircaseConfig)


@hookimpl
def morphdev_config_dirs():
    # conf/morph/spider.yaml -> morph=spider, conf/growth/staircase.yaml -> growth=staircase;
    # each extends the schema registered above (schema/morph/spider, schema/growth/staircase)
    return [str(CONF_DIR)]
