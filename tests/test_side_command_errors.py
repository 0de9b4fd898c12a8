"""The side commands (replay, export) refuse a bad option or key with the main command's one
line: the group's options, the closest key."""
from __future__ import annotations

import pytest

from morphdev.export import main as export_main
from morphdev.replay import main as replay_main


@pytest.mark.parametrize("bad,line", [
    ("sim=bulet", "morphdev: error: sim=bulet: unknown option; known: dart, mujoco"),
    ("morph=tripd", "morphdev: error: morph=tripd: unknown option; known: hexapod, octopod, quadruped"),
    ("learner.populaton=3", "morphdev: error: learner.populaton=3: learner=neat has no key 'populaton'; "
                            "did you mean learner.population?"),
])
def test_export_and_replay_targets_say_it_in_one_line(bad, line, tmp_path, capsys):
    for call in (lambda: export_main([bad, "--out", str(tmp_path / "x.xml")]),
                 lambda: replay_main(["--targets", str(tmp_path / "none.csv"), bad])):
        with pytest.raises(SystemExit) as stop:
            call()
        assert stop.value.code == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and err.startswith(line), err


def test_several_values_without_m_say_add_m(capsys):
    from morphdev.precheck import precheck

    with pytest.raises(SystemExit) as stop:
        precheck(["growth.until=0,20", "generations=2"])
    assert stop.value.code == 2
    assert capsys.readouterr().err.strip() == (
        "morphdev: error: growth.until=0,20: several values are a sweep; add -m to run one job per value "
        "(python -m morphdev -m growth.until=0,20 generations=2)")
