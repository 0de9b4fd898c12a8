"""The generation's hooks as a plugin sees them: the order of the writes, the data, the run's
own plugins (registered for one run, gone after it), and a failed write inside the save hook."""
from __future__ import annotations

import csv
import gc
import json
import signal

import pytest
from omegaconf import OmegaConf

from morphdev import hookimpl
from morphdev.experiment import plan, run_experiment
from morphdev.plugins import get_plugin_manager
from morphdev.rundir import WriteFailed

CFG = {
    "generations": 3, "seed": 0, "progress": False, "record": False,
    "sim": {"name": "mujoco"}, "morph": {"name": "legged"}, "growth": {"name": "linear", "until": 2},
    "learner": {"name": "neat", "population": 6}, "evaluator": {"name": "serial"},
}


def on_disk(run_dir) -> dict:
    """What a reader of the run directory sees now."""
    with open(run_dir / "history.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    ckpt = run_dir / "checkpoint.json"
    return {"rows": len(rows), "checkpoint": json.loads(ckpt.read_text())["generation"] if ckpt.exists() else -1}


class ForTheRun:
    """Registered by :class:`Spy` for one run; ``fail_at``: a save that fails like a full disk."""

    def __init__(self, events: list, fail_at: int | None):
        self.events, self.fail_at = events, fail_at

    @hookimpl
    def morphdev_generation_save(self, generation, run):
        self.events.append(("save", generation, on_disk(run.path)))
        if generation == self.fail_at:
            raise WriteFailed(run.path / "extra.txt", OSError(28, "No space left on device"))

    @hookimpl
    def morphdev_run_end(self, summary):
        self.events.append(("run_end", summary is not None))


class Spy:
    """A third-party plugin: ``morphdev_generation_end`` with its signature of old."""

    def __init__(self, fail_at: int | None = None):
        self.events: list = []
        self.fail_at = fail_at
        self.per_run = None

    @hookimpl
    def morphdev_run_start(self, run):
        self.events.append(("start", len(run.rows)))
        self.per_run = ForTheRun(self.events, self.fail_at)
        run.register(self.per_run)

    @hookimpl
    def morphdev_generation_end(self, generation, record, run_dir):
        self.events.append(("end", generation, record, run_dir))


@pytest.fixture
def spy_for(request):
    pm = get_plugin_manager()
    spies = []

    def make(**kw):
        spies.append(Spy(**kw))
        pm.register(spies[-1])
        return spies[-1]

    yield make
    for spy in spies:
        pm.unregister(spy)


def test_hooks_see_each_generation_after_its_row_and_before_or_after_its_checkpoint(spy_for, tmp_path):
    spy = spy_for()
    run_dir = tmp_path / "run"
    run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    with open(run_dir / "history.csv", newline="") as fh:
        written = list(csv.DictReader(fh))
    kinds = [e[0] for e in spy.events]
    assert kinds == ["start", "save", "end", "save", "end", "save", "end", "run_end"]
    for g in range(3):
        save = spy.events[1 + 2 * g]
        end = spy.events[2 + 2 * g]
        # save: the row is in history.csv, the checkpoint is still the last generation's
        assert save == ("save", g, {"rows": g + 1, "checkpoint": g - 1})
        _, generation, record, where = end
        assert (generation, where) == (g, str(run_dir))
        assert list(record)[:3] == ["generation", "stage", "leg_length_m"]
        assert {k: str(v) if not isinstance(v, float) else repr(v) for k, v in record.items()} == written[g]
    assert spy.per_run not in get_plugin_manager().get_plugins()  # registered for that run only


STOPS = (signal.SIGINT, signal.SIGTERM)


def _own_handler(signum, frame):
    """A handler of this process's own, which a stopping run must give back."""


@pytest.fixture
def own_handlers():
    """Ctrl-C and SIGTERM handled by :func:`_own_handler` during the test, as before it after."""
    kept = {sig: signal.getsignal(sig) for sig in STOPS}
    for sig in STOPS:
        signal.signal(sig, _own_handler)
    yield
    for sig, handler in kept.items():
        signal.signal(sig, handler)


class StopsAt:
    """Ctrl-C at the end of generation ``at``; notes the handlers while the run cleans up."""

    def __init__(self, at: int | None):
        self.at, self.while_ending = at, None

    @hookimpl
    def morphdev_generation_end(self, generation):
        if generation == self.at:
            raise KeyboardInterrupt

    @hookimpl
    def morphdev_run_end(self):
        self.while_ending = {sig: signal.getsignal(sig) for sig in STOPS}


@pytest.fixture
def stops_at():
    pm = get_plugin_manager()
    made = []

    def make(at: int | None = None):
        made.append(StopsAt(at))
        pm.register(made[-1])
        return made[-1]

    yield make
    for plugin in made:
        pm.unregister(plugin)


def test_a_failed_write_in_the_save_hook_keeps_the_files_of_the_last_saved_generation(spy_for, own_handlers,
                                                                                       stops_at, tmp_path):
    spy = spy_for(fail_at=1)
    watch = stops_at()
    run_dir = tmp_path / "run"
    with pytest.raises(SystemExit) as stop:
        run_experiment(plan(OmegaConf.create(CFG)), run_dir, CFG)
    assert stop.value.code == 74
    assert [e[0] for e in spy.events] == ["start", "save", "end", "save", "run_end"]
    assert spy.events[-1] == ("run_end", False)
    assert on_disk(run_dir) == {"rows": 1, "checkpoint": 0}  # the row of generation 1 is cut off again
    assert not (run_dir / "summary.json").exists()
    assert spy.per_run not in get_plugin_manager().get_plugins()
    # Ctrl-C and SIGTERM were ignored while the run cleaned up, and are this process's again.
    assert watch.while_ending == {sig: signal.SIG_IGN for sig in STOPS}
    assert {sig: signal.getsignal(sig) for sig in STOPS} == {sig: _own_handler for sig in STOPS}


def test_a_run_stopped_by_ctrl_c_gives_the_process_its_signal_handlers_back(own_handlers, stops_at, tmp_path):
    watch = stops_at(at=0)
    with pytest.raises(SystemExit) as stop:
        run_experiment(plan(OmegaConf.create(CFG)), tmp_path / "run", CFG)
    assert stop.value.code == 130
    assert watch.while_ending == {sig: signal.SIG_IGN for sig in STOPS}
    assert {sig: signal.getsignal(sig) for sig in STOPS} == {sig: _own_handler for sig in STOPS}
    assert on_disk(tmp_path / "run") == {"rows": 1, "checkpoint": 0}


def test_a_run_given_no_options_names_its_plugins_but_no_option(tmp_path):
    summary = run_experiment(plan(OmegaConf.create(CFG)), tmp_path / "run", CFG)
    best = json.loads((tmp_path / "run" / "best.json").read_text())
    for data in (summary, best):
        assert (data["morph"], data["morph_plugin"], data["growth"]["option"]) == (None, "legged", None)
    assert summary["names"]["morph"] == "legged" and summary["options"]["morph"] is None


class FreezeSeen:
    """What the garbage collector's frozen set holds while the generations run."""

    def __init__(self):
        self.counts: list[int] = []

    @hookimpl
    def morphdev_generation_end(self, generation):
        self.counts.append(gc.get_freeze_count())


@pytest.mark.parametrize("caller_froze", [False, True])
def test_the_run_keeps_long_lived_objects_out_of_the_collector_and_gives_them_back(caller_froze, tmp_path):
    """The objects that exist before the first generation are frozen for the run and
    unfrozen after it; a caller's own freeze is left as the caller made it."""
    seen = FreezeSeen()
    get_plugin_manager().register(seen)
    try:
        if caller_froze:
            gc.freeze()
        before = gc.get_freeze_count()
        run_experiment(plan(OmegaConf.create(CFG)), tmp_path / "run", CFG)
        after = gc.get_freeze_count()
    finally:
        get_plugin_manager().unregister(seen)
        gc.unfreeze()
    assert len(seen.counts) == 3  # (the counts fall a little as frozen objects are freed)
    if caller_froze:
        assert before > 0 and after > 0 and min(seen.counts) > 0  # still the caller's freeze
    else:
        assert before == after == 0 and min(seen.counts) > 1000  # the modules, configs and parts
