"""Plugin-owned config schemas: every option composes exactly as it did when each option
file restated its schema's defaults.

``tests/data/composed_configs.json`` was generated from those full option files (run this
module as a script to regenerate it, which is only right when a default is meant to
change). Each entry is compared as JSON text, so an int that became a float (``1`` vs
``1.0``) fails too: it would change a run's fingerprint and stop it from resuming.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data" / "composed_configs.json"
GROUPS = ("sim", "morph", "growth", "learner", "evaluator")
EXPERIMENTS = ("paper", "paper_small")


def _compose_all() -> dict[str, dict]:
    """Every option of every group, and the presets, composed as the CLI composes them:
    ``overrides -> {"config": task config, "hydra": preset sweep keys, "help": --help text}``."""
    from hydra import compose, initialize_config_module
    from hydra.core.global_hydra import GlobalHydra
    from omegaconf import OmegaConf

    from morphdev.__main__ import help_text
    from morphdev.cli import CONFIG_MODULE, searchpath_override

    searchpath_override([])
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


@pytest.mark.parametrize("line", sorted(_expected()))
def test_composed_config_unchanged(composed, line):
    want, got = _expected()[line], composed[line]
    assert json.dumps(got["config"], sort_keys=True) == json.dumps(want["config"], sort_keys=True)
    assert json.dumps(got["hydra"], sort_keys=True) == json.dumps(want["hydra"], sort_keys=True)


@pytest.mark.parametrize("line", sorted(_expected()))
def test_help_unchanged(composed, line):
    assert composed[line]["help"] == _expected()[line]["help"]


def test_every_option_is_covered(composed):
    assert sorted(composed) == sorted(_expected())


if __name__ == "__main__":
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(_compose_all(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {DATA}", file=sys.stderr)
