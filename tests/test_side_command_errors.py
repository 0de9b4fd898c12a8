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


def _sweep(root, jobs=3):
    """A sweep's folder as Hydra leaves it: multirun.yaml and a job directory per run."""
    root.mkdir(parents=True)
    (root / "multirun.yaml").write_text("hydra: {}\n")
    for i in range(jobs):
        (root / str(i) / ".hydra").mkdir(parents=True)
    return root


def _one_line(capsys, call) -> str:
    with pytest.raises(SystemExit) as stop:
        call()
    assert stop.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0, err
    return err


def test_replay_and_render_of_a_sweep_name_its_runs(tmp_path, capsys):
    from morphdev.render import main as render_main

    sweep = _sweep(tmp_path / "multirun" / "2026-01-01" / "12-00-00", jobs=12)
    want = (f"morphdev: error: {sweep}: this is a sweep of 12 runs, not a run; give one of its runs: "
            f"{sweep}/0, {sweep}/1, {sweep}/2 ...")
    assert _one_line(capsys, lambda: replay_main([str(sweep)])) == want
    assert _one_line(capsys, lambda: render_main([str(sweep)])) == want
    day = sweep.parent
    assert _one_line(capsys, lambda: replay_main([str(day)])) == (
        f"morphdev: error: {day}: holds 1 sweep, not a run; give one of its runs, e.g. {sweep}/0")


def test_analyze_of_one_run_says_it_has_no_reference(tmp_path, capsys):
    from morphdev.analyze import main as analyze_main

    run = tmp_path / "outputs" / "2026-01-01" / "12-00-00"
    (run / ".hydra").mkdir(parents=True)
    err = _one_line(capsys, lambda: analyze_main([str(run)]))
    assert err.startswith(f"morphdev: error: {run}: one run, with no reference to compare it against")
    assert "growth.until=0" in err and "python -m morphdev -m growth.until=0,60" in err
    assert not (run / "analysis").exists()


@pytest.mark.parametrize("rows,line", [
    (["0.1,0.2", "0.1"], "row 3 has 1 number; every row needs 2, one per column of the header (radians)"),
    (["0.1,0.2,0.3"], "row 2 has 3 numbers; every row needs 2"),
    (["0.1,abc"], "row 2, column b: 'abc' is not a number (radians)"),
])
def test_a_target_file_row_says_which_row_and_how_many_numbers(tmp_path, capsys, rows, line):
    from morphdev.replay_targets import read_targets

    path = tmp_path / "gait.csv"
    path.write_text("\n".join(["a,b", *rows]) + "\n")
    err = _one_line(capsys, lambda: read_targets(path, ["a", "b"]))
    assert err.startswith(f"morphdev: error: {path}: {line}"), err


@pytest.fixture
def held(tmp_path):
    """A directory whose lock another process holds; its pid."""
    import subprocess
    import sys

    run = tmp_path / "run"
    code = "import sys; from morphdev import rundir; rundir.lock(sys.argv[1]); print('held', flush=True); sys.stdin.read()"
    holder = subprocess.Popen([sys.executable, "-c", code, str(run)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                              text=True)
    assert holder.stdout.readline().strip() == "held"
    yield run, holder.pid
    holder.stdin.close()
    holder.wait(timeout=30)


@pytest.mark.parametrize("given,advice", [
    (True, "run elsewhere: give another hydra.run.dir"),
    (False, "start a fresh run beside it: the same command with resume=new"),
])
def test_a_busy_directory_says_how_to_run_beside_it(held, capsys, given, advice):
    from morphdev.replay import compose_config
    from morphdev.resume import guard_run_dir

    run, pid = held
    with pytest.raises(SystemExit) as stop:
        guard_run_dir(str(run), compose_config(["generations=2"]), given)
    assert stop.value.code == 75
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"morphdev: error: run directory {run.resolve()} is in use by another morphdev process "
                          f"(pid {pid} on ") and err.endswith(f"; wait for it to end or stop it, or {advice}"), err
    assert ("resume=new" in err) == (not given)


def test_a_fixed_directory_is_one_resume_new_would_refuse(tmp_path):
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from hydra.core.override_parser.overrides_parser import OverridesParser

    from morphdev.precheck import CONFIG_MODULE
    from morphdev.resume import run_dir_given

    def given(*overrides):
        GlobalHydra.instance().clear()
        try:
            with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
                cfg = compose(config_name="config", overrides=list(overrides), return_hydra_config=True)
        finally:
            GlobalHydra.instance().clear()
        return run_dir_given(cfg, OverridesParser.create().parse_overrides(list(overrides)))

    assert given(f"hydra.run.dir={tmp_path}") is True
    assert given("generations=3") is False  # outputs/${now:...}: a new directory per command
