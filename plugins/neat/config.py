"""The NEAT learner's settings, and the neat-python config they generate.

Defaults follow the authors' MultiNEAT parameters (docs/paper.md) as far as
neat-python 2.0.0 can express them; ``docs/learners.md`` has the parameter-by-parameter
mapping. The user never writes neat-python's INI file: :func:`neat_ini` builds it.
"""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import ConfigError, bounded

PROB = {"ge": 0.0, "le": 1.0}

#: Output/hidden activations the numpy network implements exactly like neat-python.
ACTIVATIONS = ("usigmoid", "sigmoid")


@dataclass
class NeatConfig:
    """``learner=neat``: neat-python 2.0.0 with the authors' MultiNEAT settings as defaults."""

    population: int = bounded(50, ge=2, help="genomes per generation (PopulationSize)")
    # --- network -----------------------------------------------------------------------
    activation: str = bounded("usigmoid", choices=list(ACTIVATIONS),
                              help="hidden and output activation; usigmoid = 1/(1+exp(-x)), MultiNEAT's unsigned sigmoid")
    activations: int = bounded(2, ge=1, help="synchronous activations per control step after a flush (authors: 2)")
    closed_loop: bool = bounded(
        False, help="closed loop: the network also gets the controlled joints' positions (rad, m) every control step")
    feed_forward: bool = bounded(False, help="False allows recurrent links (MultiNEAT RecurrentProb > 0)")
    # --- speciation --------------------------------------------------------------------
    compatibility_threshold: float = bounded(2.0, gt=0.0, help="initial compatibility threshold (CompatTreshold)")
    dynamic_compatibility: bool = bounded(True, help="move the threshold to keep min..max species (DynamicCompatibility)")
    min_species: int = bounded(2, ge=1, help="fewer species lower the threshold (MinSpecies)")
    max_species: int = bounded(7, ge=1, help="more species raise the threshold (MaxSpecies)")
    compatibility_modifier: float = bounded(0.1, ge=0.0, help="threshold step per generation (CompatTresholdModifier)")
    min_compatibility_threshold: float = bounded(0.2, gt=0.0, help="threshold floor (MinCompatTreshold)")
    compatibility_disjoint_coefficient: float = bounded(1.0, ge=0.0, help="DisjointCoeff/ExcessCoeff")
    compatibility_weight_coefficient: float = bounded(
        2.0, ge=0.0, help="coefficient of the weight differences of matching links (WeightDiffCoeff) and the bias differences of matching nodes (BiasDiffCoeff)")
    # --- selection and reproduction -------------------------------------------------------
    survival_threshold: float = bounded(0.3, gt=0.0, le=1.0, help="fraction of a species that may parent (SurvivalRate)")
    elitism: int = bounded(1, ge=0, help="champions kept per species (EliteFraction 0.02 x 50 = 1)")
    min_species_size: int = bounded(1, ge=1, help="smallest offspring share of a species (neat-python's default)")
    species_fitness_func: str = bounded("max", choices=["max", "mean", "median", "min"],
                                        help="species fitness for stagnation (MultiNEAT tracks the species' best)")
    max_stagnation: int = bounded(50, ge=1, help="generations without improvement before a species dies (SpeciesDropoffAge)")
    species_elitism: int = bounded(1, ge=0, help="best species never removed for stagnation")
    kill_worst_species_each: int = bounded(
        0, ge=0, help="every N generations drop the worst old species; 0: never (MultiNEAT 0.12 never applies its KillWorstSpeciesEach)")
    kill_worst_age: int = bounded(40, ge=0, help="only species at least this old are dropped (KillWorstAge)")
    reset_on_extinction: bool = bounded(True, help="start a new population if every species died")
    # --- mutation --------------------------------------------------------------------------
    single_structural_mutation: bool = bounded(True, help="at most one structural mutation per child (MultiNEAT: one mutation per child)")
    conn_add_prob: float = bounded(0.5, **PROB, help="MutateAddLinkProb")
    node_add_prob: float = bounded(0.5, **PROB, help="MutateAddNeuronProb")
    conn_delete_prob: float = bounded(0.01, **PROB, help="MutateRemLinkProb")
    node_delete_prob: float = bounded(0.0, **PROB, help="MutateRemSimpleNeuronProb (MultiNEAT default 0)")
    weight_init_range: float = bounded(1.0, gt=0.0, help="initial weights uniform in [-r, r] (authors: 1)")
    weight_mutate_rate: float = bounded(0.9, **PROB, help="per-link perturbation probability (WeightMutationRate)")
    weight_mutate_power: float = bounded(0.57735, ge=0.0,
                                         help="Gaussian std of a perturbation; 1/sqrt(3) = std of MultiNEAT's uniform +-WeightMutationMaxPower 1.0")
    weight_replace_rate: float = bounded(0.1, **PROB, help="per-link re-draw probability (MutateWeightsSevereProb)")
    weight_max: float = bounded(10.0, gt=0.0, help="weights clamped to [-max, max] (MaxWeight)")
    enabled_mutate_rate: float = bounded(0.0, **PROB, help="per-link enable/disable flip (no MultiNEAT counterpart)")
    bias_mutate_rate: float = bounded(0.0, **PROB, help="node bias mutation; 0: biases stay 0 (MultiNEAT's biases never reach its outputs)")
    bias_mutate_power: float = bounded(0.5, ge=0.0, help="Gaussian std of a bias perturbation")
    bias_max: float = bounded(10.0, gt=0.0, help="biases clamped to [-max, max]")
    # --- development genes (a development that evolves some: development=evolved) ----------
    development_mutate_rate: float = bounded(
        0.2, **PROB, help="per development gene and child: probability of a Gaussian perturbation (development=evolved)")
    development_mutate_power: float = bounded(
        0.1, ge=0.0, help="Gaussian std of a development gene's perturbation, in stages; the gene is clipped to [0, 1]")

    def check(self, prefix: str) -> None:
        if self.max_species < self.min_species:
            raise ConfigError(
                f"{prefix}.max_species={self.max_species}: must be >= {prefix}.min_species={self.min_species}"
            )
        if self.weight_mutate_rate + self.weight_replace_rate > 1.0 + 1e-12:
            raise ConfigError(
                f"{prefix}.weight_replace_rate={self.weight_replace_rate}: weight_mutate_rate + weight_replace_rate must be <= 1"
            )


def neat_ini(cfg: NeatConfig, n_inputs: int, n_outputs: int) -> str:
    """neat-python's INI text for ``cfg`` (parsed by ``neat.Config``; never shown to users)."""
    # neat-python draws "uniform" values in [mean - 2 stdev, mean + 2 stdev].
    w_stdev = cfg.weight_init_range / 2.0
    act = cfg.activation
    sections = {
        "NEAT": {
            "pop_size": cfg.population,
            "fitness_criterion": "max",
            "fitness_threshold": "inf",
            "no_fitness_termination": True,
            "reset_on_extinction": cfg.reset_on_extinction,
        },
        # neat.Config reads each part's section by its class name: genes.Genome and
        # speciation.SpeciesSet here.
        "Genome": {
            "num_inputs": n_inputs,
            "num_outputs": n_outputs,
            "num_hidden": 0,
            "feed_forward": cfg.feed_forward,
            # MultiNEAT's seed genome: every input linked to every output.
            "initial_connection": "full_direct",
            "compatibility_disjoint_coefficient": cfg.compatibility_disjoint_coefficient,
            "compatibility_weight_coefficient": cfg.compatibility_weight_coefficient,
            "conn_add_prob": cfg.conn_add_prob,
            "conn_delete_prob": cfg.conn_delete_prob,
            "node_add_prob": cfg.node_add_prob,
            "node_delete_prob": cfg.node_delete_prob,
            "single_structural_mutation": cfg.single_structural_mutation,
            "structural_mutation_surer": "default",
            "activation_default": act,
            "activation_options": act,
            "activation_mutate_rate": 0.0,
            "aggregation_default": "sum",
            "aggregation_options": "sum",
            "aggregation_mutate_rate": 0.0,
            "bias_init_mean": 0.0,
            "bias_init_stdev": 0.0,
            "bias_init_type": "gaussian",
            "bias_max_value": cfg.bias_max,
            "bias_min_value": -cfg.bias_max,
            "bias_mutate_power": cfg.bias_mutate_power,
            "bias_mutate_rate": cfg.bias_mutate_rate,
            "bias_replace_rate": 0.0,
            # MultiNEAT's activation slope (ActivationA) is fixed at 1: so is the response.
            "response_init_mean": 1.0,
            "response_init_stdev": 0.0,
            "response_init_type": "gaussian",
            "response_max_value": 1.0,
            "response_min_value": 1.0,
            "response_mutate_power": 0.0,
            "response_mutate_rate": 0.0,
            "response_replace_rate": 0.0,
            "weight_init_mean": 0.0,
            "weight_init_stdev": w_stdev,
            "weight_init_type": "uniform",
            "weight_max_value": cfg.weight_max,
            "weight_min_value": -cfg.weight_max,
            "weight_mutate_power": cfg.weight_mutate_power,
            "weight_mutate_rate": cfg.weight_mutate_rate,
            "weight_replace_rate": cfg.weight_replace_rate,
            "enabled_default": True,
            "enabled_mutate_rate": cfg.enabled_mutate_rate,
        },
        "SpeciesSet": {"compatibility_threshold": cfg.compatibility_threshold},
        "DefaultStagnation": {
            "species_fitness_func": cfg.species_fitness_func,
            "max_stagnation": cfg.max_stagnation,
            "species_elitism": cfg.species_elitism,
        },
        "DefaultReproduction": {
            "elitism": cfg.elitism,
            "survival_threshold": cfg.survival_threshold,
            "min_species_size": cfg.min_species_size,
        },
    }
    lines: list[str] = []
    for name, items in sections.items():
        lines.append(f"[{name}]")
        lines.extend(f"{k} = {_ini_value(v)}" for k, v in items.items())
        lines.append("")
    return "\n".join(lines)


def _ini_value(v) -> str:
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, float):
        return repr(v)
    return str(v)
