"""``python -m morphdev.analyze <sweep dir | runs.csv> [--out DIR] [--analyzer paper] [--set key=value]``.

A thin entry: the analysis itself is an ``analyzer`` plugin from the registry (the built-in
``paper`` lives in ``plugins/analysis``; a third party can register its own). This module
imports no scipy or matplotlib. Bad input (a path with no runs, an unknown analyzer, a bad
setting) is one line on stderr and exit code 2; ``HYDRA_FULL_ERROR=1`` shows the traceback.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .cli import fail
from .config import ConfigError


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m morphdev.analyze",
        description="Analyze a sweep: figures, statistics and a report (see docs/study.md).",
    )
    parser.add_argument("source", type=Path, help="a sweep directory (multirun/<date>/<time>) or a runs.csv")
    parser.add_argument("--out", type=Path, default=None,
                        help="output directory (default: <sweep dir>/analysis, or the folder of the runs.csv)")
    parser.add_argument("--analyzer", default="paper", help="registered analyzer name (default: paper)")
    parser.add_argument("--set", dest="settings", action="append", default=[], metavar="KEY=VALUE",
                        help="an analyzer setting, e.g. --set alpha=0.01 (repeatable)")
    return parser.parse_args(argv)


def default_out(source: Path) -> Path:
    return source.parent if source.is_file() else source / "analysis"


def main(argv: list[str] | None = None) -> list[Path]:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    from omegaconf import OmegaConf

    from .registry import get_registry

    try:
        section = OmegaConf.to_container(OmegaConf.from_dotlist(args.settings)) if args.settings else {}
    except Exception as err:  # OmegaConf's grammar errors: say which setting
        fail(f"--set {' '.join(args.settings)}: {err}".splitlines()[0])
    if not args.source.exists():
        fail(f"{args.source}: no such file or directory")
    try:
        analyzer = get_registry().build("analyzer", args.analyzer, section, prefix="analyzer")
        out = args.out or default_out(args.source)
        return analyzer.analyze(args.source, out)
    except ConfigError as err:
        fail(str(err))


if __name__ == "__main__":
    main()
