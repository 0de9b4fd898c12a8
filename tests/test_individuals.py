"""individuals.parquet: written by real runs of every learner, the same history with it on or
off, parents as each library makes (or does not make) them, the DuckDB queries of
docs/analysis.md on a real sweep, and the lineage command's figures."""
from __future__ import annotations

import json
import numpy as np
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

from morphdev.individuals import FILE, PARTS, read_table
from morphdev_plugins.analysis.queries import EXAMPLES, query
from morphdev_plugins.multineat.parents import derive
from tests.conftest import run_cli

SMALL = ["generations=6", "learner.population=10", "record=false", "progress=false", "seed=3"]


def history(run):
    lines = (run / "history.csv").read_text().splitlines()
    wall = lines[0].split(",").index("wall_s")  # a timing: the one column that differs between runs
    return [[v for i, v in enumerate(line.split(",")) if i != wall] for line in lines]


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    """A small real run of each learner (MuJoCo), and the neat run again with individuals=false."""
    root = tmp_path_factory.mktemp("individuals")
    out = {}
    for name, args in {"neat": ["learner=neat"], "multineat": ["learner=multineat"],
                       "cmaes": ["learner=cmaes", "learner.population=8"],
                       "neat_off": ["learner=neat", "individuals=false"]}.items():
        run = root / name
        done = run_cli(*SMALL, *args, f"hydra.run.dir={run}", cwd=root)
        assert done.returncode == 0, done.stderr
        out[name] = run
    return out


@pytest.mark.slow
def test_a_run_writes_every_individual_and_the_same_history_as_without(runs):
    assert not (runs["neat_off"] / FILE).exists() and not (runs["neat_off"] / PARTS).exists()
    assert history(runs["neat"]) == history(runs["neat_off"])
    assert (runs["neat"] / "best.json").read_text() == (runs["neat_off"] / "best.json").read_text()
    for name in ("neat", "multineat", "cmaes"):
        run = runs[name]
        assert (run / FILE).exists() and not (run / PARTS).exists()  # finished: one merged file
        tbl = read_table(run)
        hist = history(run)
        header = hist[0]
        # one row per evaluated individual, each generation's fitness statistics as history.csv's
        summary = json.loads((run / "summary.json").read_text())
        assert tbl.num_rows == summary["evaluations"]
        for line in hist[1:]:
            g = int(line[0])
            fit = np.array(tbl.filter(pc.equal(tbl["generation"], g))["fitness"].to_pylist())
            assert repr(float(fit.max())) == line[header.index("best")]
            assert repr(float(np.median(fit))) == line[header.index("median")]
        meta = pq.read_schema(run / FILE).metadata
        assert meta[b"learner"].decode() == name
        assert meta[b"parents"].decode() == {"neat": "recorded", "multineat": "derived", "cmaes": "none"}[name]


@pytest.mark.slow
def test_parents_are_individuals_of_the_generation_before(runs):
    for name in ("neat", "multineat"):
        tbl = read_table(runs[name])
        gens, ids, parents = (tbl[c].to_pylist() for c in ("generation", "id", "parents"))
        alive = {}
        for g, k in zip(gens, ids):
            alive.setdefault(g, set()).add(k)
        born = {}
        for g, k, ps in zip(gens, ids, parents):
            if g == 0:
                assert ps == [], (name, k, ps)  # the first population is made, not bred
            if k in born:  # carried over (an elite): the same individual, its parents as at birth
                assert ps == born[k][1]
                continue
            born[k] = (g, ps)
            if g > 0:
                assert 1 <= len(ps) <= 2 and set(ps) <= alive[g - 1], (name, g, k, ps)
        if name == "neat":  # neat-python records its crossovers' two parents
            assert sum(1 for g, ps in born.values() if g > 0 and len(ps) == 2) > 0
    cmaes = read_table(runs["cmaes"])
    assert all(ps == [] for ps in cmaes["parents"].to_pylist()) and cmaes["species"].null_count == cmaes.num_rows
    assert len(cmaes["params"][0].as_py()) > 0


def _neat_genes(nodes: list[dict], links: list[dict]) -> dict:
    """A neat-python genome's genes as :func:`morphdev_plugins.multineat.parents.derive` takes them."""
    out = {("link", (c["source"], c["target"])): (c["weight"], c["enabled"]) for c in links}
    out.update({("node", n["key"], n["activation"], n["aggregation"]): (n["bias"], n["response"]) for n in nodes})
    return out


@pytest.mark.slow
def test_gene_derivation_finds_neat_pythons_recorded_parents(runs):
    """The derivation MultiNEAT's parents come from, checked where the truth is known: on
    neat-python's populations, whose parents the library records. The derived mother is one
    of the recorded parents for most offspring (docs/analysis.md gives the rates on longer
    runs: 94-96 %); this short run's first generations, with few genes, are the hardest."""
    tbl = read_table(runs["neat"])
    gens = tbl["generation"].to_pylist()
    found = total = 0
    for g in range(1, max(gens) + 1):
        now = tbl.filter(pc.equal(tbl["generation"], g))
        before = tbl.filter(pc.equal(tbl["generation"], g - 1))
        old = set(before["id"].to_pylist())
        pool = [_neat_genes(n, lk) for n, lk in zip(before["nodes"].to_pylist(), before["links"].to_pylist())]
        for k, ps, n, lk in zip(*(now[c].to_pylist() for c in ("id", "parents", "nodes", "links"))):
            if k in old:
                continue
            derived = derive([_neat_genes(n, lk)], pool, before["id"].to_pylist())[0]
            assert 1 <= len(derived) <= 2 and set(derived) <= old
            total += 1
            found += derived[0] in ps
    assert total > 20
    assert found / total >= 0.75, (found, total)


@pytest.mark.slow
def test_lineage_command_draws_the_figures_and_cmaes_says_why_not(runs, tmp_path):
    for name in ("neat", "multineat"):
        out = run_cli(str(runs[name]), "--out", str(tmp_path / name), cwd=tmp_path, module="morphdev.lineage")
        assert out.returncode == 0, out.stderr
        for figure in ("lineage", "network", "species"):
            data = (tmp_path / name / f"{figure}.png").read_bytes()
            assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
        table = [line.split() for line in out.stdout.splitlines() if line.startswith("  ")]
        assert table[-1][0] == "0" and table[-1][-1] == "[]"  # back to generation 0, which has no parents
        assert [int(row[0]) for row in table] == sorted((int(row[0]) for row in table), reverse=True)
    out = run_cli(str(runs["cmaes"]), "--out", str(tmp_path / "cmaes"), cwd=tmp_path, module="morphdev.lineage")
    assert out.returncode == 0, out.stderr
    assert "learner cmaes: no lineage; it samples every generation from its search distribution" in out.stdout
    assert not (tmp_path / "cmaes" / "lineage.png").exists()
    bad = run_cli(str(tmp_path / "nowhere"), cwd=tmp_path, module="morphdev.lineage")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """A real sweep: neat, two growth settings x two seeds."""
    root = tmp_path_factory.mktemp("sweep")
    done = run_cli("-m", "growth.until=0,3", "seed=0,1", "generations=5", "learner.population=8", "record=false",
                   "progress=false", f"hydra.sweep.dir={root / 's'}", cwd=root)
    assert done.returncode == 0, done.stderr
    return root / "s"


def _runs(sweep):
    """Each run's table and condition, read with pyarrow (what the queries must agree with)."""
    out = {}
    for job in sorted(p for p in sweep.iterdir() if (p / FILE).exists()):
        summary = json.loads((job / "summary.json").read_text())
        out[job] = (read_table(job), (summary["morph"], summary["growth"]["until"]))
    return out


@pytest.mark.slow
def test_species_counts_query(sweep):
    got = query(EXAMPLES["species_counts"], sweep).to_pylist()
    want: dict = {}
    for tbl, cond in _runs(sweep).values():
        for g in sorted(set(tbl["generation"].to_pylist())):
            n = len(set(tbl.filter(pc.equal(tbl["generation"], g))["species"].to_pylist()))
            want.setdefault((*cond, g), []).append(n)
    assert len(got) == len(want) == 2 * 5
    for row in got:
        counts = want[(row["morph"], row["until"], row["generation"])]
        assert (row["species_min"], row["species_max"], row["runs"]) == (min(counts), max(counts), len(counts))
        assert row["species_median"] == pytest.approx(float(np.median(counts)))


@pytest.mark.slow
def test_gene_survival_query(sweep):
    got = {r["innovation"]: r for r in query(EXAMPLES["gene_survival"], sweep).to_pylist()}
    spans: dict = {}
    for tbl, _ in _runs(sweep).values():
        last_generation = max(tbl["generation"].to_pylist())
        seen: dict = {}
        for g, links in zip(tbl["generation"].to_pylist(), tbl["links"].to_pylist()):
            for link in links:
                first, last = seen.get(link["innovation"], (g, g))
                seen[link["innovation"]] = (min(first, g), max(last, g))
        for k, (first, last) in seen.items():
            spans.setdefault(k, []).append((last - first + 1, last == last_generation))
    assert set(got) == set(spans)
    for k, rows in spans.items():
        assert got[k]["runs"] == len(rows)
        assert got[k]["generations_survived"] == pytest.approx(float(np.median([n for n, _ in rows])))
        assert got[k]["share_alive_at_end"] == pytest.approx(np.mean([alive for _, alive in rows]))
    assert got[1]["runs"] == 4  # every run starts with the inputs' links to the first output


@pytest.mark.slow
def test_best_lineage_query(sweep):
    from morphdev_plugins.analysis.individuals import columns, lineage

    got = query(EXAMPLES["best_lineage"], sweep).to_pylist()
    want: dict = {}
    for tbl, cond in _runs(sweep).values():
        chain = lineage(columns(tbl))  # the figure's lineage: the same individuals
        per_generation: dict = {}
        for a in chain:
            for g, f in zip(a.generations, a.fitness):
                per_generation[g] = max(per_generation.get(g, -np.inf), f)
        assert min(per_generation) == 0  # back to generation 0
        for g, f in per_generation.items():
            want.setdefault((*cond, g), []).append(f)
    assert {(r["morph"], r["until"], r["generation"]) for r in got} == set(want)
    for r in got:
        values = want[(r["morph"], r["until"], r["generation"])]
        assert r["runs"] == len(values) and r["lineage_fitness"] == pytest.approx(float(np.median(values)))
    assert {r["until"] for r in got} == {0, 3}


def test_the_docs_show_the_queries_the_tests_run():
    from tests.conftest import ROOT

    page = (ROOT / "docs" / "analysis.md").read_text()
    import re

    blocks = re.findall(r"^```sql\n(.*?)^```", page, flags=re.S | re.M)
    assert [b.rstrip("\n") for b in blocks] == [sql.replace("{sweep}", "<sweep>") for sql in EXAMPLES.values()]


@pytest.mark.slow
def test_disk_full_while_writing_a_part_keeps_the_saved_generations_and_the_rerun_finishes(tmp_path):
    """The part's temp file made a symlink to /dev/full: the kernel's own ENOSPC."""
    args = ["learner.population=4", "seed=8", "record=false", "progress=false"]
    straight, run = tmp_path / "straight", tmp_path / "run"
    assert run_cli(*args, "generations=5", f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    assert run_cli(*args, "generations=3", f"hydra.run.dir={run}", cwd=tmp_path).returncode == 0
    saved = {name: (run / name).read_bytes() for name in ("checkpoint.json", "history.csv", FILE)}
    (run / PARTS).mkdir()
    (run / PARTS / "generation-000003.parquet.tmp").symlink_to("/dev/full")
    out = run_cli(*args, "generations=5", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 74, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and f"cannot write {run / PARTS / 'generation-000003.parquet'}" in lines[0], out.stderr
    assert "No space left on device" in lines[0] and "generations up to 2 are saved" in lines[0]
    assert {name: (run / name).read_bytes() for name in saved} == saved
    assert read_table(run).equals(read_table(straight).filter(pc.less_equal(read_table(straight)["generation"], 2)))
    out = run_cli(*args, "generations=5", f"hydra.run.dir={run}", cwd=tmp_path)  # room again: it finishes
    assert out.returncode == 0, out.stderr
    assert history(run) == history(straight)
    assert read_table(run).equals(read_table(straight)) and not (run / PARTS).exists()


@pytest.mark.slow
def test_the_analyzer_draws_every_run_beside_an_unchanged_report(sweep, tmp_path):
    from morphdev.analyze import main as analyze_main

    written = analyze_main([str(sweep), "--out", str(tmp_path / "with"), "--set", "formats=[png]"])
    page = (tmp_path / "with" / "individuals.md").read_text()
    assert tmp_path / "with" / "individuals.md" in written
    for until in (0, 3):
        for seed in (0, 1):
            for figure in ("lineage", "network", "species"):
                name = f"quadruped_until{until}_seed{seed}_{figure}.png"
                assert (tmp_path / "with" / "individuals" / name).stat().st_size > 5000
                assert f"(individuals/{name})" in page
    analyze_main([str(sweep), "--out", str(tmp_path / "without"), "--set", "formats=[png]", "--set", "individuals=none"])
    assert not (tmp_path / "without" / "individuals.md").exists()
    assert (tmp_path / "with" / "report.md").read_text() == (tmp_path / "without" / "report.md").read_text()


def test_network_marks_recurrent_links_and_names_the_joints():
    from morphdev_plugins.analysis.individuals import network, positions

    nodes = [{"key": k} for k in (0, 1, 5, 6)]  # neat-python: outputs 0, 1; hidden 5, 6
    links = [{"source": -1, "target": 5, "weight": 1.0}, {"source": 5, "target": 6, "weight": -0.5},
             {"source": 6, "target": 5, "weight": 0.3}, {"source": 6, "target": 0, "weight": 2.0},
             {"source": -2, "target": 1, "weight": 0.1}, {"source": 1, "target": 1, "weight": 0.2},
             {"source": -2, "target": 0, "weight": 9.0, "enabled": False}]
    net = network(nodes, links, ["hip", "knee"])
    assert net.labels == {-1: "sine", -2: "bias", 0: "hip", 1: "knee", 5: "5", 6: "6"}
    recurrent = {(s, t) for s, t, _, r in net.links if r}
    assert recurrent == {(6, 5), (1, 1)}  # the link closing the loop and the self-loop
    assert (-2, 0) not in {(s, t) for s, t, _, _ in net.links}  # a disabled link is not drawn
    pos = positions(net)
    assert pos[-1][0] == 0 and pos[5][0] == 1 and pos[6][0] == 2 and pos[0][0] == pos[1][0] == 3
    multineat = network([{"id": 1, "type": "input"}, {"id": 2, "type": "bias"}, {"id": 3, "type": "output"},
                         {"id": 4, "type": "hidden"}],
                        [{"source": 1, "target": 4, "weight": 1.0, "recurrent": False},
                         {"source": 4, "target": 3, "weight": 1.0, "recurrent": False},
                         {"source": 3, "target": 4, "weight": -1.0, "recurrent": True}], ["hip"])
    assert multineat.labels == {1: "sine", 2: "bias", 3: "hip", 4: "4"}
    assert {(s, t) for s, t, _, r in multineat.links if r} == {(3, 4)}
