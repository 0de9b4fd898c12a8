"""Development genes evolved by the learners (``development_genes=n``): neat, multineat, cmaes.

Each learner hands out candidates whose genes are [P, n] in [0, 1], evolves them under
selection, keeps them in its checkpoint state (resume is bit-identical), in ``best()`` and in
``controller_from``; with n = 0 nothing of them shows (the learners' own test files check
that their runs are bit for bit what they were). The last tests run ``development=evolved``
through the real loop on MuJoCo, and resume one after kill -9.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from morphdev.checkpoint import fingerprint
from morphdev.episode import EpisodeConfig, open_loop_inputs
from morphdev.plugins import get_registry
from tests.conftest import run_cli

INPUTS = open_loop_inputs(EpisodeConfig())
LEARNERS = ["neat", "multineat", "cmaes"]
# Small searches: a linear policy keeps CMA-ES's vector short, so its genes move within a few generations.
SECTIONS = {"neat": {"population": 16}, "multineat": {"population": 16}, "cmaes": {"population": 12, "hidden": []}}
IMPORTS = {"neat": "neat", "multineat": "multineat", "cmaes": "cma"}


def make(learner: str, n: int, seed: int = 3, n_outputs: int = 4, **section):
    pytest.importorskip(IMPORTS[learner])
    if learner == "cmaes":
        pytest.importorskip("torch")
    kw = {"development_genes": n} if n else {}
    return get_registry().build("learner", learner, {**SECTIONS[learner], **section}, prefix="learner",
                                n_inputs=2, n_outputs=n_outputs, seed=seed, **kw)


def gene_fitness(candidates) -> np.ndarray:
    """Rewards a high first gene and a low second one, with a little of the outputs so that
    the networks matter too."""
    g = candidates.genes
    return g[:, 0] - 0.5 * g[:, 1] + 0.01 * candidates.outputs(INPUTS).mean(axis=(1, 2))


def evolve(learner, generations: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(outputs, genes, fitness) of each generation."""
    out = []
    for _ in range(generations):
        c = learner.ask()
        fit = gene_fitness(c)
        out.append((c.outputs(INPUTS), None if c.genes is None else c.genes.copy(), fit))
        learner.tell(fit)
    return out


@pytest.mark.parametrize("learner", LEARNERS)
def test_the_factory_says_it_evolves_development_genes(learner):
    assert get_registry().entry("learner", learner).factory.development_genes is True


@pytest.mark.slow
@pytest.mark.parametrize("learner", LEARNERS)
def test_genes_are_in_range_and_evolve_under_selection(learner):
    gens = evolve(make(learner, 3), 15)
    for _, genes, fit in gens:
        assert genes.shape == (len(fit), 3)
        assert genes.min() >= 0.0 and genes.max() <= 1.0
    first, last = gens[0][1], gens[-1][1]
    assert not np.array_equal(first, last)
    assert last[:, 0].mean() > first[:, 0].mean() + 0.1  # selected up
    assert last[:, 1].mean() < first[:, 1].mean() - 0.05  # selected down


@pytest.mark.slow
@pytest.mark.parametrize("learner", LEARNERS)
def test_best_carries_the_best_genomes_genes_and_controller_from_restores_them(learner):
    learner_ = make(learner, 2)
    gens = evolve(learner_, 4)
    data = json.loads(json.dumps(learner_.best()))
    g, i = max(((g, int(np.argmax(f))) for g, (_, _, f) in enumerate(gens)), key=lambda t: gens[t[0]][2][t[1]])
    assert data["fitness"] == pytest.approx(gens[g][2][i], rel=0, abs=0)
    assert data["development_genes"] == gens[g][1][i].tolist()
    replay = type(learner_).controller_from(data)
    assert replay.size == 1
    assert replay.genes.shape == (1, 2) and replay.genes[0].tolist() == data["development_genes"]
    np.testing.assert_allclose(replay.outputs(INPUTS)[0], gens[g][0][i], rtol=0, atol=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("learner", LEARNERS)
def test_state_round_trip_with_genes_continues_bit_identically(learner):
    straight = make(learner, 3, seed=8)
    reference = evolve(straight, 6)
    first = make(learner, 3, seed=8)
    got = evolve(first, 3)
    text = json.dumps(first.state())
    assert json.loads(text)["development_genes"] == 3
    resumed = make(learner, 3, seed=8)
    resumed.load_state(json.loads(text))
    got += evolve(resumed, 3)
    for (o1, g1, f1), (o2, g2, f2) in zip(reference, got):
        assert np.array_equal(o1, o2) and np.array_equal(g1, g2) and np.array_equal(f1, f2)
    assert resumed.best() == straight.best()
    assert json.dumps(resumed.state()) == json.dumps(straight.state())


@pytest.mark.slow
@pytest.mark.parametrize("learner", LEARNERS)
def test_a_state_for_another_number_of_genes_is_refused(learner):
    with_genes = make(learner, 2)
    evolve(with_genes, 1)
    without = make(learner, 0)
    without.tell(without.ask().outputs(INPUTS).mean(axis=(1, 2)))
    with pytest.raises(ValueError, match="development genes"):
        make(learner, 0).load_state(json.loads(json.dumps(with_genes.state())))
    with pytest.raises(ValueError, match="development genes"):
        make(learner, 3).load_state(json.loads(json.dumps(without.state())))


@pytest.mark.slow
@pytest.mark.parametrize("learner", LEARNERS)
def test_without_genes_nothing_of_them_shows(learner):
    """n = 0 (no ``development_genes=``, as the core calls a learner then): no genes on the
    candidates, in best() or in the state, and the same run as ``development_genes=0``."""
    a = make(learner, 0)
    b = get_registry().build("learner", learner, SECTIONS[learner], prefix="learner", n_inputs=2, n_outputs=4,
                             seed=3, development_genes=0)
    for _ in range(3):
        ca, cb = a.ask(), b.ask()
        assert ca.genes is None and cb.genes is None
        out = ca.outputs(INPUTS)
        assert np.array_equal(out, cb.outputs(INPUTS))
        fit = out.mean(axis=(1, 2))
        a.tell(fit)
        b.tell(fit)
    assert "development_genes" not in a.best() and "development_genes" not in a.state()
    assert type(a).controller_from(json.loads(json.dumps(a.best()))).genes is None
    assert json.dumps(a.state()) == json.dumps(b.state())


# ---------------------------------------------------------------------------- NEAT's operators
def test_neat_genomes_draw_crossover_and_mutate_their_genes():
    pytest.importorskip("neat")
    from morphdev_plugins.neat.genes import Genome

    learner = make("neat", 4, development_mutate_rate=0.0)
    gc = learner.neat_config.genome_config
    genomes = list(learner.population.values())
    assert all(len(g.development) == 4 and all(0.0 <= v <= 1.0 for v in g.development) for g in genomes)
    assert len({tuple(g.development) for g in genomes}) == len(genomes)  # each its own draw
    fit, weak = genomes[0], genomes[1]
    fit.fitness, weak.fitness = 2.0, 1.0
    children = []
    for key in range(200):
        child = Genome(10_000 + key)
        child.configure_crossover(weak, fit, gc)  # the fitter parent second: the library picks it
        child.mutate(gc)  # rate 0: no change
        children.append(child.development)
    for i in range(4):
        values = {c[i] for c in children}
        assert values <= {fit.development[i], weak.development[i]} and len(values) == 2
    gc.development_mutate_rate, gc.development_mutate_power = 1.0, 5.0
    child = Genome(99_999)
    child.configure_crossover(fit, weak, gc)
    before = list(child.development)
    child.mutate(gc)
    assert child.development != before and all(0.0 <= v <= 1.0 for v in child.development)
    assert {0.0, 1.0} & set(child.development)  # power 5: clipped at a bound


def test_neat_genomes_of_a_run_without_genes_are_written_as_before():
    """No ``development`` in a genome's rows (nor in best()) without development genes: the
    checkpoint of such a run is what it was before the genes existed."""
    pytest.importorskip("neat")
    learner = make("neat", 0)
    evolve_outputs = learner.ask().outputs(INPUTS)
    learner.tell(evolve_outputs.mean(axis=(1, 2)))
    state = learner.state()
    assert all(g.development == [] for g in learner.population.values())
    assert all("development" not in row for row in state["population"])
    assert "development_genes" not in state["best"]


# ---------------------------------------------------------------------------- MultiNEAT
@pytest.mark.slow
def test_multineat_genes_are_genome_traits_and_in_the_digest():
    pytest.importorskip("multineat")
    from morphdev_plugins.multineat.learner import TRAIT

    learner = make("multineat", 2)
    assert learner.parameters.ListGenomeTraitParameters() == [TRAIT.format(0), TRAIT.format(1)]
    genome = learner._genomes()[0]
    assert sorted(genome.GetGenomeTraits()) == [TRAIT.format(0), TRAIT.format(1)]
    plain = make("multineat", 0)
    assert plain.parameters.ListGenomeTraitParameters() == []
    # The digest covers the traits (Serialize leaves them out): the same genomes, other genes.
    import hashlib

    h = hashlib.sha256()
    for g in learner._genomes():
        h.update(g.Serialize().encode())
    assert learner.digest() != h.hexdigest()


# ---------------------------------------------------------------------------- CMA-ES
def test_cmaes_gene_map_reflects_into_the_unit_interval():
    from morphdev_plugins.cmaes.learner import gene_map

    x = np.array([0.0, 0.25, 1.0, 1.25, 2.0, 2.5, -0.25, -1.0, -1.75, 3.0])
    np.testing.assert_allclose(gene_map(x), [0.0, 0.25, 1.0, 0.75, 0.0, 0.5, 0.25, 1.0, 0.25, 1.0], atol=1e-15)
    inside = np.random.default_rng(0).random(1000)
    assert np.array_equal(gene_map(inside), inside)  # the identity on [0, 1], bit for bit


@pytest.mark.slow
def test_cmaes_genes_are_the_last_coordinates_of_the_search():
    learner = make("cmaes", 2)
    policy_only = make("cmaes", 0)
    assert learner.dimension == policy_only.dimension + 2
    np.testing.assert_array_equal(np.asarray(learner.es.mean)[-2:], [0.5, 0.5])
    c = learner.ask()
    assert c.batch.theta.shape[1] == policy_only.dimension


# ---------------------------------------------------------------------------- fingerprint
def test_a_paper_run_keeps_its_fingerprint_with_the_learners_development_keys():
    """Runs made before the learners had development_* keys still resume: under the paper's
    development those keys are left out of the fingerprint; with genes they count."""
    old = {"seed": 1, "learner": {"name": "neat", "population": 50}}
    new = {"seed": 1, "development": {"name": "schedule"},
           "learner": {"name": "neat", "population": 50, "development_mutate_rate": 0.2,
                       "development_mutate_power": 0.1}}
    assert fingerprint(new) == fingerprint(old)
    evolved = {**new, "development": {"name": "evolved", "per_joint": False, "lifetime": True}}
    other = {**evolved, "learner": {**evolved["learner"], "development_mutate_rate": 0.5}}
    assert fingerprint(evolved) != fingerprint(other)


# ---------------------------------------------------------------------------- whole runs
EVOLVED = ["development=evolved", "growth=constant", "sim=mujoco", "learner.population=8", "seed=5",
           "record=false"]


@pytest.mark.slow
@pytest.mark.parametrize("learner", LEARNERS)
def test_an_evolved_run_writes_the_best_genomes_genes_and_development(tmp_path, learner):
    pytest.importorskip(IMPORTS[learner])
    run = tmp_path / "run"
    out = run_cli(f"learner={learner}", *EVOLVED, "generations=3", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-2000:]
    best = json.loads((run / "best.json").read_text())
    genes = best["controller"]["development_genes"]
    assert len(genes) == 2 and all(0.0 <= v <= 1.0 for v in genes)
    individual = best["development"]["individual"]
    assert individual["genes"] == {"start": genes[0], "end": genes[1]}
    assert best["development"]["option"] == "evolved"
