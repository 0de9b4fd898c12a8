"""docs/scripts/cross_engine.py: its gaits, one real short episode per importable engine, the
CSV and Markdown writers, and that the committed table is the committed CSV's."""
from __future__ import annotations

import importlib.util
import sys
from dataclasses import replace

import numpy as np
import pytest

from morphdev.episode import EpisodeConfig
from morphdev.plugins import get_registry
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


def _body(ce, option: str, stage: float, **keys):
    kind, section = ce.morph_configs([option])[option]
    return get_registry().build("morphology", kind, {**section, **keys}, prefix="morph").body(stage)


def _foot_y(axis, angle):
    """y of a unit foot hanging straight down (0, 0, -1) below a joint with ``axis``, after
    turning by ``angle`` (Rodrigues; the axis is perpendicular to the foot)."""
    u, v = np.asarray(axis, float), np.array([0.0, 0.0, -1.0])
    return np.cross(u, v)[1] * np.sin(angle)


@pytest.mark.parametrize("option", ["quadruped", "hexapod", "octopod"])
def test_gaits_are_fixed_functions_of_the_leg_layout(ce, option):
    body = _body(ce, option, 1.0)
    lo, hi = body.control_ranges()
    for name, gait in ce.GAITS.items():
        a, b = gait(body, 30), gait(body, 30)
        assert a.shape == (30, body.n_controls) and np.array_equal(a, b), name
        assert np.all(a >= lo) and np.all(a <= hi), name
    # The trot has the phases and the swing of morphdev.testing.gaits.trot; only the lift's
    # sign may differ, so the two agree on every column up to sign.
    ours, theirs = ce.GAITS["trot"](body, 30), trot(body, 30)
    swing = [j.name.endswith("_swing") for j in body.controlled]
    assert np.array_equal(ours[:, swing], theirs[:, swing])
    assert np.array_equal(np.abs(ours), np.abs(theirs))
    assert not np.array_equal(ce.GAITS["wave"](body, 30), ce.GAITS["trot"](body, 30))
    assert not ce.GAITS["stand"](body, 30).any()


@pytest.mark.parametrize("layout", ["scene", "compact"])
def test_every_lift_swings_its_foot_outward(ce, layout):
    # The scene layout's lift axes are -x on both sides, the compact layout's mirrored: on
    # either, every lifted foot must move away from the midline (+y left, -y right), so that
    # the gait is the same on both sides.
    body = _body(ce, "hexapod", 1.0, layout=layout)
    for name, gait in ce.GAITS.items():
        targets = gait(body, 30)
        for a, joint in enumerate(body.controlled):
            if joint.name.endswith("_lift"):
                outward = 1.0 if joint.name[-6] == "l" else -1.0
                y = np.array([_foot_y(joint.axis, t) for t in targets[:, a]])
                assert np.all(outward * y >= 0.0), (name, joint.name)
                assert name == "stand" or np.any(outward * y > 0.0), (name, joint.name)


def test_trot_is_morphdev_testing_trot_where_lifts_are_mirrored(ce):
    body = _body(ce, "hexapod", 1.0, layout="compact")
    assert np.array_equal(ce.GAITS["trot"](body, 30), trot(body, 30))


@pytest.mark.slow
def test_trot_keeps_its_heading_on_the_authors_hexapod(ce):
    # With one lift sign for both sides the hexapod's short-legged trot turned by roughly a
    # quarter to a half turn on every engine; mirrored, it keeps within a few degrees.
    from morphdev.testing.kinematics import quat_rotate

    episode = EpisodeConfig()
    sims = ce.build_simulators(ce.ENGINES, episode, log=lambda _: None)
    if not sims:
        pytest.skip("no physics engine importable")
    body = _body(ce, "hexapod", 0.0)
    try:
        for engine, sim in sims.items():
            q = sim.trajectory(body, ce.GAITS["trot"](body, episode.control_steps)).quaternions[-1, 0]
            ahead = quat_rotate(q, np.array([1.0, 0.0, 0.0]))
            heading = np.degrees(np.arctan2(ahead[1], ahead[0]))
            assert abs(heading) < 20.0, (engine, heading)
    finally:
        for sim in sims.values():
            sim.close()


@pytest.mark.slow
def test_morph_configs_are_the_shipped_yaml(ce):
    configs = ce.morph_configs()
    assert list(configs) == ["quadruped", "hexapod", "octopod"]
    assert [c[1]["legs"] for c in configs.values()] == [4, 6, 8]
    assert all(kind == "legged" and "name" not in section for kind, section in configs.values())


@pytest.mark.slow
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
