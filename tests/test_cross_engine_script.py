"""docs/scripts/cross_engine.py: its gaits, one real short episode per importable engine, the
CSV and Markdown writers, and that the committed table is the committed CSV's."""
from __future__ import annotations

import importlib.util
import sys
from dataclasses import replace

import numpy as np
import pytest

from morphdev.episode import EpisodeConfig
from morphdev.registry import get_registry
from morphdev.testing.gaits import trot
from tests.conftest import ROOT

SCRIPT = ROOT / "docs" / "scripts" / "cross_engine.py"


@pytest.fixture(scope="module")
def ce():
    spec = importlib.util.spec_from_file_location("cross_engine", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is made
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop(spec.name, None)


def _body(ce, option: str, stage: float):
    kind, section = ce.morph_configs([option])[option]
    return get_registry().build("morphology", kind, section, prefix="morph").body(stage)


@pytest.mark.parametrize("option", ["quadruped", "hexapod", "octopod"])
def test_gaits_are_fixed_functions_of_the_leg_layout(ce, option):
    body = _body(ce, option, 1.0)
    lo, hi = body.control_ranges()
    for name, gait in ce.GAITS.items():
        a, b = gait(body, 30), gait(body, 30)
        assert a.shape == (30, body.n_controls) and np.array_equal(a, b), name
        assert np.all(a >= lo) and np.all(a <= hi), name
    # The shared law with the trot's phases is the trot of morphdev.testing.gaits.
    same = ce.phased_gait(body, 30, lambda pair, side, pairs: np.pi * ((pair + side) % 2))
    assert np.array_equal(same, trot(body, 30))
    assert not np.array_equal(ce.GAITS["wave"](body, 30), ce.GAITS["trot"](body, 30))
    assert not ce.GAITS["stand"](body, 30).any()


def test_morph_configs_are_the_shipped_yaml(ce):
    configs = ce.morph_configs()
    assert list(configs) == ["quadruped", "hexapod", "octopod"]
    assert [c[1]["legs"] for c in configs.values()] == [4, 6, 8]
    assert all(kind == "legged" and "name" not in section for kind, section in configs.values())


def test_one_gait_one_morph_every_importable_engine(ce, tmp_path):
    episode = replace(EpisodeConfig(), control_steps=5)
    sims = ce.build_simulators(ce.ENGINES, episode, log=lambda _: None)
    if not sims:
        pytest.skip("no physics engine importable")
    try:
        rows = ce.measure(sims, ce.morph_configs(["quadruped"]), stages=[1.0], gaits=["trot"],
                          episode=episode, log=lambda _: None)
        body = _body(ce, "quadruped", 1.0)
        for sim in sims.values():
            err = ce.tracking_error(sim, body, ce.GAITS["trot"](body, episode.control_steps))
            assert set(err) == {"swing", "lift"} and all(0.0 < e < 0.5 for e in err.values()), err
    finally:
        for sim in sims.values():
            sim.close()
    assert [r.engine for r in rows] == list(sims)
    for r in rows:
        assert (r.morph, r.legs, r.stage, r.extension, r.gait) == ("quadruped", 4, 1.0, 0.075, "trot")
        assert not r.unstable and np.isfinite(r.fitness) and abs(r.fitness) < 0.5

    path = tmp_path / "out.csv"
    ce.write_csv(rows, path)
    assert ce.read_csv(path) == rows  # exact round trip
    assert path.read_text().splitlines()[0].startswith("engine,engine_version,morph,legs,stage")

    table = ce.markdown_table(rows, episode)
    lines = table.splitlines()
    assert lines[0] == "| robot | stage (extension) | gait | " + " | ".join(sims) + " | spread | spread / median |"
    body_lines = [ln for ln in lines[2:] if ln.startswith("| quadruped")]
    assert len(body_lines) == 1 and body_lines[0].startswith("| quadruped | 1 (75.0 mm) | trot | ")
    assert all(f" {ce._metres(r.fitness)} " in body_lines[0] for r in rows)
    assert "5 control steps" in table

    doc = tmp_path / "page.md"
    doc.write_text(f"intro\n{ce.BEGIN}\nold\n{ce.END}\noutro\n")
    ce.write_doc(table, doc)
    ce.write_doc(table, doc)  # idempotent
    assert doc.read_text() == f"intro\n{ce.BEGIN}\n{table}{ce.END}\noutro\n"


def test_missing_markers_refused(ce):
    with pytest.raises(ValueError, match="markers"):
        ce.replace_between_markers("no markers here", "x")


def test_committed_table_is_the_committed_csv(ce):
    rows = ce.read_csv(ce.CSV_PATH)
    keys = {(r.engine, r.morph, r.stage, r.gait) for r in rows}
    assert len(keys) == len(rows) == 3 * 3 * 2 * len(ce.GAITS)
    doc = ce.DOC.read_text()
    between = doc[doc.index(ce.BEGIN) + len(ce.BEGIN) + 1: doc.index(ce.END)]
    assert between == ce.markdown_table(rows)
