"""Variants: what tells a study's runs apart besides morphology, growth.until and seed.

A run's *setup* is what it was configured with: ``.hydra/config.yaml``, the Hydra choices
(``.hydra/hydra.yaml``) and the overrides (``.hydra/overrides.yaml``). Candidate keys are
every overridden key, every config-group choice and ``generations``; the *variant keys* are
the candidates whose values differ between runs, plus the ones asked for (``--by``). Each
run's variant is its value for each variant key, e.g. ``learner=multineat, sim.servo=pd``;
every variant has its own reference and its own family of tests.

Never variant keys: ``seed``, ``growth.until`` and ``morph`` (the study's own dimensions),
``hydra`` (where and how jobs ran) and the ``ignore`` setting's keys (settings that do not
change a run's result: progress, recording, tracking, evaluator). ``growth`` keys are compared among
the growth runs only: the reference grows nothing, so ``growth=none`` against
``growth=linear`` is not a variant.
"""
from __future__ import annotations

import json
import math

from morphdev.config import ConfigError

NONE = "-"  # the value of a key a run does not have
STUDY_KEYS = ("seed", "growth.until", "morph")
# how a run is shown, recorded, tracked and spread over cores
DEFAULT_IGNORE = ("progress", "record", "tracker", "evaluator")


def is_growth(key: str) -> bool:
    """A key of the growth schedule (its choice or one of its settings)."""
    return key == "growth" or key.startswith(("growth.", "growth/"))


def _under(key: str, prefix: str) -> bool:
    return key == prefix or key.startswith((prefix + ".", prefix + "/"))


def excluded(key: str, ignore) -> bool:
    """A key that never makes a variant (the study's dimensions, Hydra's own, ignored ones)."""
    return key in STUDY_KEYS or _under(key, "hydra") or any(_under(key, p) for p in ignore)


def fmt(value) -> str:
    """A config value as text, the same whether it came from a config file or an override."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and value.is_integer() and not math.isinf(value):
        return str(int(value)) if abs(value) < 2**53 else repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value, sort_keys=True, separators=(",", ":"))
    return str(value)


def literal(text: str):
    """An override's value as Hydra would type it (int, float, bool, null or text)."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("null", "none", "~"):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text.strip().strip("'\"")


def override_items(lines) -> dict[str, str]:
    """``[+|++|~]key[=value]`` lines as {key: value} (a deletion ``~key`` has value None)."""
    out: dict[str, str] = {}
    for line in lines or []:
        key, sep, value = str(line).partition("=")
        key = key.lstrip("+~").split("@", 1)[0].strip()
        if key:
            out[key] = value if sep else None
    return out


def _lookup(config: dict, key: str):
    node = config
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return NONE
        node = node[part]
    return node


def _flatten(node, prefix: str = "") -> dict[str, str]:
    if isinstance(node, dict) and node:
        out = {}
        for k, v in node.items():
            out.update(_flatten(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: fmt(node)} if prefix else {}


class RunSetup:
    """A run directory's setup: its config, Hydra choices and overrides.

    ``pending`` marks a job of the design that never wrote its directory: its config is the
    sweep's base config (``multirun.yaml``), on which its overrides are not applied yet.
    """

    def __init__(self, config: dict, choices: dict, overrides: dict, pending: bool = False):
        self.config, self.choices, self.overrides, self.pending = config or {}, choices or {}, overrides, pending

    def fixed_keys(self) -> list[str]:
        """Keys that are variant keys whatever the values: none for a run directory."""
        return []

    def candidates(self) -> list[str]:
        """Keys that become variant keys where their values differ between runs."""
        return list(dict.fromkeys([*self.overrides, *self.choices, "generations"]))

    def knows(self, key: str) -> bool:
        """Whether this setup tells the run's value for ``key``: a run directory always does."""
        return True

    def value(self, key: str) -> str:
        """This run's value for ``key`` as text; :data:`NONE` if it has none."""
        if self.pending and key in self.overrides:
            raw = self.overrides[key]
            return NONE if raw is None else fmt(literal(raw))
        if key in self.choices:
            return NONE if self.choices[key] is None else str(self.choices[key])
        node = _lookup(self.config, key)
        if isinstance(node, dict):
            # a config group written without Hydra's choices: its name tells the option
            return str(node["name"]) if "name" in node else fmt(node)
        return node if node is NONE else fmt(node)

    def leaves(self) -> dict[str, str]:
        """Every leaf of the config, ``{"sim.revolute_kp": "5", ...}`` (empty when pending)."""
        return {} if self.pending else _flatten(self.config)


class TableSetup:
    """A run read back from ``runs.csv``: its variant columns, and the setup columns (the keys
    that were the same for all the runs of its study) of a runs.csv that has them."""

    def __init__(self, columns: dict[str, str], generations: int, constants: dict[str, str] | None = None):
        self.columns, self.generations, self.constants = columns, generations, dict(constants or {})

    def fixed_keys(self) -> list[str]:
        """The variant columns: chosen when the runs.csv was written, so kept all."""
        return list(self.columns)

    def candidates(self) -> list[str]:
        """``generations`` (from ``generations_expected``: studies of other lengths never pool)
        and the setup columns (they become variant keys beside a source that differs in one)."""
        return list(dict.fromkeys(["generations", *self.constants]))

    def knows(self, key: str) -> bool:
        """Only its columns and ``generations``: a key a runs.csv left out was the same for all
        the runs of its study (it told none apart), with a value it does not keep unless its
        setup columns do."""
        return key in self.columns or key in self.constants or key == "generations"

    def value(self, key: str) -> str:
        if key in self.columns:
            return self.columns[key]
        if key in self.constants:
            return self.constants[key]
        return str(self.generations) if key == "generations" else NONE

    def leaves(self) -> dict[str, str]:
        return {}


def label(variant: dict[str, str]) -> str:
    """``learner=multineat, sim.servo=pd``; empty for a study without variant keys."""
    return ", ".join(f"{k}={v}" for k, v in variant.items())


def natural(value: str) -> tuple:
    """Sort key: numbers by value before text, text alphabetically."""
    try:
        return (0, float(value), "")
    except ValueError:
        return (1, 0.0, value)


def _differs(runs, key: str, reference: int) -> bool:
    # a run whose runs.csv does not keep the key neither splits nor joins: its value is unknown
    pool = [r for r in runs if r.setup is not None and r.setup.knows(key)
            and not (is_growth(key) and r.until == reference)]
    return len({r.setup.value(key) for r in pool}) > 1


def _unrecorded(runs, keys: list[str], candidates, ignore) -> list[str]:
    """A note on the candidate keys that some runs' runs.csv does not keep, pooled with the
    runs that have them (a design finished by a second sweep beside its committed runs.csv)."""
    pooled = [k for k in candidates if k not in keys and not excluded(k, ignore)
              and any(not r.setup.knows(k) for r in runs)]
    if not pooled:
        return []
    blind = sum(1 for r in runs if any(not r.setup.knows(k) for k in pooled))
    shown = ", ".join(f"{k}={'/'.join(sorted({r.setup.value(k) for r in runs if r.setup.knows(k)}))}"
                      for k in pooled)
    return [f"{blind} of the {len(runs)} runs come from a runs.csv that does not record {', '.join(pooled)} "
            f"(one value for all its runs): they are pooled with the runs that do ({shown}); "
            "`--by KEY` keeps them apart, `--fill KEY=VALUE` names their value"]


def assign(runs, by=(), ignore=DEFAULT_IGNORE, reference: int = 0, fill=None) -> tuple[list[str], list[str]]:
    """Set every run's ``variant``; return the variant keys and notes for the report.

    The keys: those in ``by`` (in that order), then those in ``fill``, then a ``runs.csv``'s
    variant columns, then the candidates whose values differ between runs (alphabetically).
    ``fill`` (key -> value) is the value of a run that does not have the key: a runs.csv
    written without that column (its runs' engine, say, when it held one engine only). A note
    names the config leaves that differ between runs without being variant keys (a changed
    default between two sweeps, say): they are pooled unless given with ``by``.
    """
    fill = {k: fmt(v) for k, v in (fill or {}).items()}
    with_setup = [r for r in runs if r.setup is not None]
    for key in by:
        if key not in fill and all(r.setup.value(key) == NONE for r in with_setup):
            known = sorted(k for k in {k for r in with_setup for k in r.setup.candidates() + r.setup.fixed_keys()}
                           if not excluded(k, ()))
            raise ConfigError(f"--by {key}: no run has that key (overridden or chosen here: {', '.join(known)})")
    keys = list(dict.fromkeys([*by, *fill, *(k for r in with_setup for k in r.setup.fixed_keys())]))
    candidates = dict.fromkeys(k for r in with_setup for k in r.setup.candidates())
    keys += sorted(k for k in candidates if k not in keys and not excluded(k, ignore) and _differs(runs, k, reference))
    filled = dict.fromkeys(fill, 0)
    for run in runs:
        values = {k: run.setup.value(k) if run.setup is not None else NONE for k in keys}
        for k in fill:
            if values[k] == NONE:
                values[k] = fill[k]
                filled[k] += 1
        run.variant = values
    notes = [f"{n} of the {len(runs)} runs record no {k}: {k}={fill[k]} was given them (--fill)"
             for k, n in filled.items() if n]
    return keys, notes + _unrecorded(with_setup, keys, candidates, ignore) + \
        _unexplained(with_setup, keys, ignore, reference)


def _unexplained(runs, keys: list[str], ignore, reference: int) -> list[str]:
    leaves = [(r, r.setup.leaves()) for r in runs]
    names = dict.fromkeys(k for _, ls in leaves for k in ls)
    differ = []
    for name in names:
        # morph.* follows the morphology; a leaf below a variant key (learner.*) follows that key
        if excluded(name, ignore) or _under(name, "morph") or any(_under(name, k) for k in keys):
            continue
        pool = [ls for r, ls in leaves if ls and not (is_growth(name) and r.until == reference)]
        if len({ls.get(name, NONE) for ls in pool}) > 1:
            differ.append(name)
    if not differ:
        return []
    shown = ", ".join(differ[:8]) + (f" and {len(differ) - 8} more" if len(differ) > 8 else "")
    return [f"the runs' configs also differ in {shown}, which no override or choice sets: those runs are "
            "pooled; `--by KEY` compares them as variants"]


#: Never in a study's setup: how a run was shown while it ran, and ``generations``, which the
#: design names already (runs.csv: ``generations_expected``).
NOT_SETUP = ("progress", "generations")


def setup(runs, keys: list[str], reference: int = 0) -> dict[str, str]:
    """The study's setup: every candidate key (config-group options, overridden keys) that is
    not a variant key and that every run has with the same value;
    ``growth`` keys among the growth runs only (the reference grows nothing). The study's own
    dimensions (morph, growth.until, seed) and Hydra's keys are left out. Empty when some run
    does not record a key (a runs.csv written without setup columns)."""
    with_setup = [r for r in runs if r.setup is not None]
    if not with_setup:
        return {}
    candidates = dict.fromkeys(k for r in with_setup for k in r.setup.candidates())
    out = {}
    for key in candidates:
        if key in keys or excluded(key, NOT_SETUP):
            continue
        pool = [r for r in with_setup if not (is_growth(key) and r.until == reference)]
        if not pool or not all(r.setup.knows(key) for r in pool):
            continue
        values = {r.setup.value(key) for r in pool}
        if len(values) == 1 and NONE not in values:
            out[key] = values.pop()
    # the engine first, then the other groups' options, then keys, alphabetically
    order = {"sim": 0, "learner": 1, "development": 2, "growth": 3, "evaluator": 4, "record": 5}
    return dict(sorted(out.items(), key=lambda kv: (order.get(kv[0], 6 if "." not in kv[0] else 7), kv[0])))
