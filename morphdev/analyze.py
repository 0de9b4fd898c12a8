"""Analysis: the :class:`Analyzer` interface, and its command
``python -m morphdev.analyze <sweep dir | runs.csv> ... [--out DIR] [--by KEYS] [--fill K=V] [--analyzer NAME] [--set K=V]``.

The command is a thin entry: the analysis itself is an ``analyzer`` plugin from the registry
(the built-in ``paper`` lives in ``plugins/analysis``; a third party can register its own). This module
imports no scipy or matplotlib. Bad input (a path with no runs, an unknown analyzer, a bad
setting) is one line on stderr and exit code 2; ``HYDRA_FULL_ERROR=1`` shows the traceback.
"""
from __future__ import annotations

import argparse
import sys
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

from .exits import fail
from .config import ConfigError


class Analyzer(ABC):
    """Turns finished runs into figures, tables and tests. Constructed as ``cls(config)``."""

    def __init__(self, config: Any):
        self.config = config

    @abstractmethod
    def analyze(self, sweep_dir: Path, out_dir: Path) -> list[Path]:
        """Read every run under ``sweep_dir``, write results to ``out_dir``, return the files."""


DESCRIPTION = """\
Analyze a sweep: figures, statistics and a report (see docs/analysis.md).

Runs are grouped by morphology, growth.until and variant. The variant keys are the keys
whose values differ between runs (overridden keys, config-group choices such as learner or
sim, generations), besides seed and growth.until, plus any given with --by. Each variant is
compared with its own reference (G = 0 of the same variant), Holm-corrected within its own
tests. Several sources are read as one study, each run's variant from its own config."""

EPILOG = """\
examples:
  python -m morphdev.analyze multirun/2025-01-01/12-00-00
  python -m morphdev.analyze sweepA sweepB sweepC --out docs/results/fidelity
  python -m morphdev.analyze sweepA --by learner,sim.servo
  python -m morphdev.analyze docs/results/mujoco_quadruped/runs.csv sweepB --by sim --fill sim=mujoco --out DIR
  python -m morphdev.analyze docs/results/quadruped_150/runs.csv --out docs/results/quadruped_150"""


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m morphdev.analyze", description=DESCRIPTION, epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sources", nargs="+", type=Path, metavar="source",
                        help="a sweep directory (multirun/<date>/<time>), a folder of sweeps, or a runs.csv; "
                             "several are analyzed as one study")
    parser.add_argument("--out", type=Path, default=None,
                        help="output directory (default: <sweep dir>/analysis, or the folder of the runs.csv; "
                             "required with several sources)")
    parser.add_argument("--by", action="append", default=[], metavar="KEY[,KEY]",
                        help="variant keys to compare even where they do not differ, e.g. --by learner,sim.servo "
                             "(repeatable; the paper analyzer's setting `by`)")
    parser.add_argument("--fill", action="append", default=[], metavar="KEY=VALUE",
                        help="the value of KEY for runs whose source does not record it, e.g. --fill sim=mujoco for a "
                             "runs.csv of one engine analyzed beside other engines' sweeps (repeatable; the paper "
                             "analyzer's setting `fill`)")
    parser.add_argument("--analyzer", default="paper", help="registered analyzer name (default: paper)")
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                        help="an analyzer setting, e.g. --set alpha=0.01 (repeatable)")
    return parser.parse_args(argv)


def default_out(source: Path) -> Path:
    return source.parent if source.is_file() else source / "analysis"


def main(argv: list[str] | None = None) -> list[Path]:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    from omegaconf import OmegaConf

    from .plugins import get_registry

    try:
        section = OmegaConf.to_container(OmegaConf.from_dotlist(args.settings)) if args.settings else {}
    except Exception as err:  # OmegaConf's grammar errors: say which setting
        fail(f"--set {' '.join(args.settings)}: {err}".splitlines()[0])
    by = [k.strip() for item in args.by for k in item.split(",") if k.strip()]
    if by:
        section["by"] = list(dict.fromkeys([*section.get("by", []), *by]))
    for item in args.fill:
        key, eq, value = item.partition("=")
        if not eq or not key.strip() or not value.strip():
            fail(f"--fill {item}: give KEY=VALUE, e.g. --fill sim=mujoco")
        section.setdefault("fill", {})[key.strip()] = value.strip()
    for source in args.sources:
        if not source.exists():
            fail(f"{source}: no such file or directory")
    if len(args.sources) > 1 and args.out is None:
        fail("several sources: give --out DIR for the analysis of them together")
    try:
        analyzer = get_registry().build("analyzer", args.analyzer, section, prefix="analyzer")
        out = args.out or default_out(args.sources[0])
        # one source as a path, as every analyzer takes it; several as a list
        return analyzer.analyze(args.sources[0] if len(args.sources) == 1 else list(args.sources), out)
    except ConfigError as err:
        fail(str(err))


if __name__ == "__main__":
    main()
