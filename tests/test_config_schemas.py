"""Plugin-owned config schemas: every option composes exactly as it did when each option
file restated its schema's defaults.

``tests/data/composed_configs.json`` was generated from those full option files (run this
module as a script to regenerate it, which is only right when a default is meant to
change). Each entry is compared as JSON text, so an int that became a float (``1`` vs
``1.0``) fails too: it would change a run's fingerprint and stop it from resuming.
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest
import yaml

from tests.conftest import run_cli

DATA = Path(__file__).resolve().parent / "data" / "composed_configs.json"
GROUPS = ("sim", "morph", "growth", "learner", "evaluator")
EXPERIMENTS = ("paper", "paper_small")
# Keys a schema gained after the fixture was made, with their default as JSON: a new key with
# its default changes nothing that ran before; anything else in a composed config must not move.
ADDED_SINCE = {"learner.closed_loop": "false",
               # development genes' mutation (learner=neat; learner=multineat)
               "learner.development_mutate_rate": "0.2", "learner.development_mutate_power": "0.1",
               "learner.development_mutation_rate": "0.5", "learner.development_mutation_max_power": "0.1",
               # the development group, its default the paper's (the fingerprint leaves it out)
               "development.name": '"schedule"',
               # the episode's preroll, none by default
               "episode.preroll_steps": "0",
               # falls (episode.fall), which change nothing by default
               "episode.fall": '"none"', "episode.fall_when": '"tilt_or_touch"', "episode.fall_angle": "60.0",
               "episode.fall_height": "0.005",
               # individuals.parquet, written by default (it changes no result)
               "individuals": "true",
               # how a backend takes moments that break the triangle inequality: its own way
               "sim.inertia": '"auto"'}
# Values a preset changed on purpose since the fixture was made (its committed results name the
# old value on their command lines): {preset's overrides: {key: value as JSON}}, for every line
# that starts with the preset's overrides.
PRESET_CHANGES = {"+experiment=paper": {"episode.preroll_steps": "10", "sim.inertia": '"given"'}}


def _changed_on_purpose(line: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for preset, keys in PRESET_CHANGES.items():
        if line == preset or line.startswith(preset + " "):
            out.update(keys)
    return out


def _compose_all() -> dict[str, dict]:
    """Every option of every group, and the presets, composed as the CLI composes them:
    ``overrides -> {"config": task config, "hydra": preset sweep keys, "help": --help text}``."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    from morphdev.__main__ import help_text
    from morphdev.plugins import use_plugin_configs
    from morphdev.precheck import CONFIG_MODULE

    use_plugin_configs()
    lines: list[list[str]] = []
    GlobalHydra.instance().clear()
    try:
        with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
            loader = GlobalHydra.instance().config_loader()
            for group in GROUPS:
                lines += [[f"{group}={option}"] for option in loader.get_group_options(group)]
    finally:
        GlobalHydra.instance().clear()
    lines += [[f"+experiment={e}"] for e in EXPERIMENTS]
    lines += [["+experiment=paper", f"morph={m}"] for m in ("hexapod", "octopod")]
    lines += [["hydra/launcher=slurm"]]
    out = {}
    for overrides in lines:
        GlobalHydra.instance().clear()
        try:
            with initialize_config_module(config_module=CONFIG_MODULE, version_base="1.3"):
                cfg = compose(config_name="config", overrides=overrides, return_hydra_config=True)
        finally:
            GlobalHydra.instance().clear()
        task = {k: OmegaConf.to_container(cfg[k], resolve=True) if OmegaConf.is_config(cfg[k]) else cfg[k]
                for k in cfg if k != "hydra"}
        hydra = {"mode": str(cfg.hydra.mode),
                 "sweeper_params": OmegaConf.to_container(cfg.hydra.sweeper.params or OmegaConf.create({})),
                 "launcher": OmegaConf.to_container(cfg.hydra.launcher, resolve=False)}
        out[" ".join(overrides)] = {"config": task, "hydra": hydra, "help": help_text(overrides)}
    return out


@pytest.fixture(scope="module")
def composed() -> dict[str, dict]:
    return _compose_all()


def _expected() -> dict[str, dict]:
    return json.loads(DATA.read_text())


def _flat(data, prefix: str = "") -> dict[str, str]:
    """``{"a.b": "<value as JSON>"}``: each leaf as JSON text (types included)."""
    if isinstance(data, dict):
        out = {}
        for k, v in data.items():
            out.update(_flat(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: json.dumps(data, sort_keys=True)}


@pytest.mark.slow
@pytest.mark.parametrize("line", sorted(_expected()))
def test_composed_config_unchanged(composed, line):
    want, got = _expected()[line], composed[line]
    on_purpose = _changed_on_purpose(line)
    for part in ("config", "hydra"):
        a, b = _flat(got[part]), _flat(want[part])
        expected = lambda k: on_purpose[k] if part == "config" and k in on_purpose else (
            ADDED_SINCE.get(k) if k not in b else b[k])
        changed = {k: (a.get(k), b.get(k)) for k in sorted(set(a) | set(b)) if a.get(k) != expected(k)}
        assert not changed, f"{line}: {part} (now, before): {changed}"


# Options and groups added after the fixture was made: new choices change nothing that ran before.
ADDED_OPTIONS = {"growth": {"constant"}, "sim": {"ode"}, "experiment": {"development_study"},
                 "learner": {"mapelites"}}
# the development group; learner=mapelites's descriptor, a group nested in learner's; the tracker group
ADDED_GROUPS = ("development", "learner/descriptor", "tracker")


def _help_rows(text: str) -> list[str]:
    """--help's lines without what was added since the fixture: new keys, new options in the
    group lists, and the sections of new groups (a title line down to its blank line)."""
    added = tuple(f"  {k}=" for k in ADDED_SINCE)
    rows, skipping = [], False
    for r in text.splitlines():
        if skipping:
            skipping = bool(r.strip())
            continue
        group, sep, options = r.partition(": ")
        if r.startswith(tuple(f"{g}=" for g in ADDED_GROUPS)):
            skipping = True
            continue
        if sep and group in ADDED_GROUPS:
            continue
        if sep and group in ADDED_OPTIONS:
            r = f"{group}: " + ", ".join(o for o in options.split(", ") if o not in ADDED_OPTIONS[group])
        if not r.startswith(added):
            rows.append(" ".join(r.split()))  # a longer new key widens its section's columns
    return rows


@pytest.mark.slow
@pytest.mark.parametrize("line", sorted(_expected()))
def test_help_unchanged(composed, line):
    assert _help_rows(composed[line]["help"]) == _help_rows(_expected()[line]["help"])


@pytest.mark.slow
def test_every_option_is_covered(composed):
    new = {f"{group}={option}" for group, options in ADDED_OPTIONS.items() for option in options}
    assert sorted(set(composed) - new) == sorted(_expected())


if __name__ == "__main__":
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(_compose_all(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {DATA}", file=sys.stderr)


# A third-party growth schedule whose option file lists only what differs from its schema.
TAU_MODULE = '''
import math
from dataclasses import dataclass
from pathlib import Path

from morphdev import hookimpl
from morphdev.config import bounded
from morphdev.growth import GrowthSchedule


@dataclass
class SaturatingConfig:
    tau: float = bounded(20.0, gt=0.0, help="time constant (generations)")
    until: int = bounded(60, ge=1, help="generation from which the body is fully grown")


class SaturatingGrowth(GrowthSchedule):
    def stage(self, generation: int) -> float:
        return 1.0 if generation >= self.config.until else 1.0 - math.exp(-generation / self.config.tau)

    def ends_at(self) -> int:
        return self.config.until


@hookimpl
def morphdev_register(registry):
    registry.add("growth", "saturating", SaturatingGrowth, config=SaturatingConfig)


@hookimpl
def morphdev_config_dirs():
    return [str(Path(__file__).parent / "conf")]
'''
TAU_OPTION = """\
defaults:
  - /schema/growth/saturating@_here_
  - _self_
until: 30
"""


@pytest.fixture
def tau_plugin(tmp_path) -> dict:
    """The plugin as an installed distribution (its entry point in a dist-info) on PYTHONPATH."""
    site = tmp_path / "site"
    (site / "morphdev_tau" / "conf" / "growth").mkdir(parents=True)
    (site / "morphdev_tau" / "__init__.py").write_text(TAU_MODULE)
    (site / "morphdev_tau" / "conf" / "growth" / "saturating.yaml").write_text(TAU_OPTION)
    info = site / "morphdev_tau-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: morphdev-tau\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[morphdev]\ntau = morphdev_tau\n")
    return {"PYTHONPATH": os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH")) if p)}


@pytest.mark.slow
def test_an_option_listing_only_its_differences_can_be_overridden(tau_plugin, tmp_path):
    """``growth.tau`` is not in the option file: its schema brings it, so it can be set."""
    r = run_cli("growth=saturating", "growth.tau=5", "--cfg", "job", cwd=tmp_path, env=tau_plugin)
    assert r.returncode == 0, r.stderr
    growth = yaml.safe_load(r.stdout)["growth"]
    assert growth == {"name": "saturating", "tau": 5.0, "until": 30}  # tau typed by the schema: 5 -> 5.0
    r = run_cli("growth=saturating", "growth.tau=fast", "--cfg", "job", cwd=tmp_path, env=tau_plugin)
    assert r.returncode == 2
    assert r.stderr.strip() == ("morphdev: error: growth.tau: Value 'fast' of type 'str' could not be "
                                "converted to Float")
    r = run_cli("growth=saturating", "growth.tau=0", "--cfg", "job", cwd=tmp_path, env=tau_plugin)
    assert r.returncode == 2 and r.stderr.strip() == "morphdev: error: growth.tau=0.0: must be > 0.0"
    r = run_cli("growth=saturating", "growth.tua=5", cwd=tmp_path, env=tau_plugin)
    assert r.returncode == 2 and r.stderr.strip() == (
        "morphdev: error: growth.tua=5: growth=saturating has no key 'tua'; did you mean growth.tau?")


def test_option_files_list_only_what_differs_from_their_schema():
    """Every shipped option file extends its plugin's schema and sets no key to its default."""
    import dataclasses

    from morphdev.plugins import GROUP_KINDS, SCHEMA_GROUP, config_dirs, get_registry

    kinds = GROUP_KINDS
    files = [p for d in config_dirs() for p in sorted(Path(d).glob("*/*.yaml"))]
    assert len(files) >= 19
    for path in files:
        data = yaml.safe_load(path.read_text()) or {}
        group = path.parent.name
        extends = [d for d in data.pop("defaults", []) if isinstance(d, str) and d.startswith(f"/{SCHEMA_GROUP}/")]
        assert len(extends) == 1, f"{path}: extends no schema"
        name = extends[0].removeprefix(f"/{SCHEMA_GROUP}/{group}/").removesuffix("@_here_")
        schema = get_registry().entry(kinds[group], name).config
        defaults = {f.name: f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
                    for f in dataclasses.fields(schema)}
        same = [k for k, v in data.items() if k in defaults and defaults[k] == v]
        assert not same, f"{path}: restates its schema's defaults: {same}"
        assert set(data) <= set(defaults), f"{path}: keys its schema lacks: {set(data) - set(defaults)}"
