"""``python -m morphdev.lineage <run dir> [--out DIR] [--format png]``.

Draws a run's best individual's lineage (its ancestry back to generation 0, fitness and
species along it), its network (NEAT and MultiNEAT) and the species over generations, from
the run's individuals.parquet, and prints the ancestry as a table. A learner without parents
(CMA-ES) gets one line saying why instead of a lineage. A thin entry: the figures are drawn by
the analysis plugin (``plugins/analysis/individuals.py``), so that ``import morphdev`` loads
neither pyarrow nor matplotlib. Bad input is one line on stderr and exit code 2.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .exits import fail

EPILOG = """\
examples:
  python -m morphdev.lineage outputs/2025-01-01/12-00-00             # lineage.png, network.png, species.png in the run
  python -m morphdev.lineage outputs/2025-01-01/12-00-00 --out figs --format svg"""


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m morphdev.lineage", description=__doc__.split("\n\n")[1],
                                     epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path, help="a run directory (its individuals.parquet)")
    parser.add_argument("--out", type=Path, default=None, help="folder of the figures (default: the run directory)")
    parser.add_argument("--format", action="append", default=None, choices=["png", "svg", "pdf"],
                        help="figure format (repeatable; default png)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> list[Path]:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if not args.run.is_dir():
        fail(f"{args.run}: no such run directory")
    from .individuals import read_table

    try:
        tbl = read_table(args.run)
    except FileNotFoundError as err:
        fail(str(err))
    from morphdev_plugins.analysis.individuals import columns, draw_run, lineage, no_lineage

    files, lines = draw_run(args.run, args.out or args.run, tuple(args.format or ["png"]), tbl=tbl)
    meta = {k.decode(): v.decode() for k, v in (tbl.schema.metadata or {}).items()}
    if no_lineage(meta.get("learner", "?"), meta.get("parents", "unknown")) is None:
        chain = lineage(columns(tbl))
        print(f"lineage of the best individual (parents {meta.get('parents')}): generation born, id, species, "
              "best fitness (m), parents")
        for a in chain:
            print(f"  {a.generations[0]:>5}  {a.id:>7}  {a.species if a.species is not None else '-':>7}  "
                  f"{max(a.fitness):+.4f}  {a.parents}")
    for line in lines:
        print(line)
    for path in files:
        print(f"lineage: wrote {path}")
    return files


if __name__ == "__main__":
    main()
