"""A sweep's individuals with DuckDB: one query over every run's individuals.parquet.

``read_parquet('<sweep>/**/individuals.parquet', filename = true)`` reads every finished
run of a sweep at once; ``parse_dirpath(filename)`` is the run's directory, which joins it to
the run's summary.json (its morphology, growth and seed) read the same way. :data:`EXAMPLES`
are the three queries docs/analysis.md shows (a test runs each on a real sweep);
:func:`sweep_individuals` is what the paper analyzer reads to draw each run's figures.
duckdb is imported when a query runs.
"""
from __future__ import annotations

from pathlib import Path

# Every run's rows, and every run's condition (from its summary.json).
_COMMON = """\
ind AS (
    SELECT parse_dirpath(filename) AS run, generation, id, parents, species, fitness
    FROM read_parquet('{sweep}/**/individuals.parquet', filename = true, union_by_name = true)
),
runs AS (
    SELECT parse_dirpath(filename) AS run, morph, growth.until AS until, seed
    FROM read_json('{sweep}/**/summary.json', filename = true, union_by_name = true)
)"""

#: The fitness of the best lineage per condition: each run's best individual and its
#: ancestors back to generation 0 (following at each birth the parent that was fitter in the
#: generation before), the lineage's best fitness in each generation, its median over the
#: seeds of each condition (morphology, growth.until).
BEST_LINEAGE = """\
WITH RECURSIVE
""" + _COMMON + """,
born AS (   -- each individual's first generation, and the parents it was born of
    SELECT run, id, min(generation) AS born, arg_min(parents, generation) AS parents FROM ind GROUP BY run, id
),
step AS (   -- each individual's fitter parent
    SELECT c.run, c.id, arg_max(p.id, p.fitness) AS parent
    FROM (SELECT run, id, born, unnest(parents) AS pid FROM born) c
    JOIN ind p ON p.run = c.run AND p.id = c.pid AND p.generation = c.born - 1
    GROUP BY c.run, c.id
),
lineage AS (
    SELECT run, arg_max(id, fitness) AS id FROM ind GROUP BY run
    UNION ALL
    SELECT l.run, s.parent FROM lineage l JOIN step s ON s.run = l.run AND s.id = l.id
),
per_run AS (
    SELECT i.run, i.generation, max(i.fitness) AS fitness
    FROM (SELECT DISTINCT run, id FROM lineage) l JOIN ind i ON i.run = l.run AND i.id = l.id
    GROUP BY i.run, i.generation
)
SELECT r.morph, r.until, p.generation, median(p.fitness) AS lineage_fitness, count(*) AS runs
FROM per_run p JOIN runs r ON r.run = p.run
GROUP BY r.morph, r.until, p.generation
ORDER BY r.morph, r.until, p.generation"""

#: Species counts per generation across seeds: each run's number of species in each
#: generation, and their median, least and most over the runs of each condition.
SPECIES_COUNTS = """\
WITH
""" + _COMMON + """,
per_run AS (
    SELECT run, generation, count(DISTINCT species) AS species FROM ind GROUP BY run, generation
)
SELECT r.morph, r.until, p.generation, median(p.species) AS species_median, min(p.species) AS species_min,
       max(p.species) AS species_max, count(*) AS runs
FROM per_run p JOIN runs r ON r.run = p.run
GROUP BY r.morph, r.until, p.generation
ORDER BY r.morph, r.until, p.generation"""

#: How often a gene survived: each link gene (its innovation number) in every run it arose
#: in, the generations from its first to its last in the population, and whether it was still
#: there in the run's last generation; per innovation, over the runs.
GENE_SURVIVAL = """\
WITH
genes AS (
    SELECT parse_dirpath(filename) AS run, generation, unnest(links).innovation AS innovation
    FROM read_parquet('{sweep}/**/individuals.parquet', filename = true, union_by_name = true)
),
spans AS (
    SELECT run, innovation, min(generation) AS first, max(generation) AS last FROM genes GROUP BY run, innovation
),
ends AS (SELECT run, max(generation) AS last_generation FROM genes GROUP BY run)
SELECT s.innovation, count(*) AS runs, median(s.last - s.first + 1) AS generations_survived,
       avg(CAST(s.last = e.last_generation AS DOUBLE)) AS share_alive_at_end
FROM spans s JOIN ends e ON e.run = s.run
GROUP BY s.innovation
ORDER BY runs DESC, generations_survived DESC, s.innovation"""

EXAMPLES = {"best_lineage": BEST_LINEAGE, "species_counts": SPECIES_COUNTS, "gene_survival": GENE_SURVIVAL}


def query(sql: str, sweep: Path):
    """Run one of :data:`EXAMPLES` (or any SQL with ``{sweep}``) on ``sweep``: a pyarrow Table."""
    import duckdb

    with duckdb.connect() as con:
        return con.sql(sql.format(sweep=_literal(sweep))).to_arrow_table()


def _literal(path: Path) -> str:
    """``path`` inside a SQL string literal (quotes doubled)."""
    return str(Path(path).resolve()).replace("'", "''")


def has_individuals(sweep: Path) -> bool:
    """Whether any run under ``sweep`` has an individuals.parquet."""
    return Path(sweep).is_dir() and next(Path(sweep).glob("**/individuals.parquet"), None) is not None


def sweep_individuals(sweep: Path) -> dict[Path, object]:
    """Every finished run's individuals under ``sweep``, read with one DuckDB query: run
    directory -> a pyarrow Table (generation, individual, id, parents, species, fitness) whose
    metadata is the file's (the learner, how its parents are known)."""
    import duckdb

    where = _literal(sweep)
    with duckdb.connect() as con:
        rows = con.sql(f"""
            SELECT parse_dirpath(filename) AS run, generation, individual, id, parents, species, fitness
            FROM read_parquet('{where}/**/individuals.parquet', filename = true, union_by_name = true)
            ORDER BY run, generation, individual""").to_arrow_table()
        meta = con.sql(f"""
            SELECT parse_dirpath(file_name) AS run, decode(key) AS key, decode(value) AS value
            FROM parquet_kv_metadata('{where}/**/individuals.parquet')
            WHERE decode(key) <> 'ARROW:schema'""").fetchall()
    import pyarrow.compute as pc

    out = {}
    for run in pc.unique(rows["run"]).to_pylist():
        tbl = rows.filter(pc.equal(rows["run"], run)).drop_columns(["run"])
        kv = {k: v for r, k, v in meta if r == run}
        out[Path(run)] = tbl.replace_schema_metadata(kv)
    return out


def _lineage_lines(tbl) -> list[str]:
    """The run's best individual and its ancestry in words (nothing for a learner without parents)."""
    from .individuals import columns, lineage, no_lineage

    meta = {k.decode(): v.decode() for k, v in (tbl.schema.metadata or {}).items()}
    if no_lineage(meta.get("learner", "?"), meta.get("parents", "unknown")) is not None:
        return []
    chain = lineage(columns(tbl))
    best, first = chain[0], chain[-1]
    species = len({a.species for a in chain})
    return [f"Best individual: id {best.id}, {max(best.fitness):.4f} m (generation "
            f"{best.generations[int(max(range(len(best.fitness)), key=best.fitness.__getitem__))]}); "
            f"{len(chain)} ancestors back to generation {first.generations[0]} (id {first.id}), in {species} "
            f"species; parents {meta.get('parents')}.", ""]


def draw_sweep(sweep: Path, out_dir: Path, labels: dict[str, str], formats=("png",), dpi: int = 120,
               log=print) -> tuple[list[Path], list[str]]:
    """Each finished run's lineage, network and species figures (:func:`.individuals.draw_run`)
    into ``out_dir``, named ``<label>_lineage.png`` ... with ``labels`` (run directory relative
    to ``sweep`` -> its label); the Markdown lines showing them (individuals.md, beside ``out_dir``)."""
    from .individuals import draw_run

    found = sweep_individuals(sweep)
    files: list[Path] = []
    lines = ["Each run's individuals, read with one DuckDB query (`read_parquet('<sweep>/**/"
             "individuals.parquet')`): the best individual's lineage, its network and the species over "
             "generations (docs/analysis.md).", ""]
    root = Path(sweep).resolve()
    for run, tbl in sorted(found.items()):
        rel = str(Path(run).resolve().relative_to(root)) if Path(run).resolve().is_relative_to(root) else str(run)
        label = labels.get(rel, rel.replace("/", "_"))
        drawn, said = draw_run(Path(run), out_dir, formats, dpi, tbl=tbl, prefix=f"{label}_")
        files += drawn
        pngs = [p for p in drawn if p.suffix == ".png"] or drawn
        lines += [f"### {label}", "", *_lineage_lines(tbl)] + [f"- {line}" for line in said] + ([""] if said else [])
        lines += [f"![{p.stem}]({out_dir.name}/{p.name})" for p in pngs] + [""]
        log(f"analyze: {label}: {len(drawn)} figures of its individuals")
    return files, lines
