"""Settings of the MultiNEAT learner (``learner=multineat``), defaulting to the authors' values.

The learner starts from the authors' whole parameter table (:mod:`.authors`). The named keys
below override the most used of its fields (:data:`PARAMETERS` maps each key to its
``MultiNEAT.Parameters`` field; their defaults are read from the table, so the two cannot
disagree). Any other field, of the table or not, can be set through ``params`` by its
MultiNEAT name (e.g. ``+learner.params.OldAgePenalty=0.5``); fields the authors did not set
keep MultiNEAT 0.12's own defaults.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from morphdev.config import ConfigError, bounded

from .authors import AUTHORS_PARAMETERS

PROB = {"ge": 0.0, "le": 1.0}
A = AUTHORS_PARAMETERS  # short: the named keys below read their defaults from it

#: config key -> MultiNEAT.Parameters field (MultiNEAT spells "Treshold").
PARAMETERS = {
    "population": "PopulationSize",
    "min_species": "MinSpecies",
    "max_species": "MaxSpecies",
    "dynamic_compatibility": "DynamicCompatibility",
    "compat_threshold": "CompatTreshold",
    "survival_rate": "SurvivalRate",
    "crossover_rate": "CrossoverRate",
    "overall_mutation_rate": "OverallMutationRate",
    "mutate_add_link_prob": "MutateAddLinkProb",
    "mutate_add_neuron_prob": "MutateAddNeuronProb",
    "mutate_rem_link_prob": "MutateRemLinkProb",
    "recurrent_prob": "RecurrentProb",
    "mutate_weights_prob": "MutateWeightsProb",
    "mutate_weights_severe_prob": "MutateWeightsSevereProb",
    "weight_mutation_rate": "WeightMutationRate",
    "weight_mutation_max_power": "WeightMutationMaxPower",
    "max_weight": "MaxWeight",
    "elite_fraction": "EliteFraction",
    "young_age_threshold": "YoungAgeTreshold",
    "old_age_threshold": "OldAgeTreshold",
    "species_dropoff_age": "SpeciesDropoffAge",
    "kill_worst_species_each": "KillWorstSpeciesEach",
    "kill_worst_age": "KillWorstAge",
}


@dataclass
class MultineatConfig:
    """``learner=multineat``: MultiNEAT 0.12 with the authors' parameters as defaults."""

    population: int = bounded(A["PopulationSize"], ge=2, help="PopulationSize (MultiNEAT's per-species rounding lets the actual size drift)")
    min_species: int = bounded(A["MinSpecies"], ge=1, help="MinSpecies")
    max_species: int = bounded(A["MaxSpecies"], ge=1, help="MaxSpecies")
    dynamic_compatibility: bool = bounded(A["DynamicCompatibility"], help="DynamicCompatibility")
    compat_threshold: float = bounded(A["CompatTreshold"], gt=0.0, help="CompatTreshold (initial)")
    survival_rate: float = bounded(A["SurvivalRate"], gt=0.0, le=1.0, help="SurvivalRate")
    crossover_rate: float = bounded(A["CrossoverRate"], **PROB, help="CrossoverRate")
    overall_mutation_rate: float = bounded(A["OverallMutationRate"], **PROB, help="OverallMutationRate")
    mutate_add_link_prob: float = bounded(A["MutateAddLinkProb"], **PROB, help="MutateAddLinkProb")
    mutate_add_neuron_prob: float = bounded(A["MutateAddNeuronProb"], **PROB, help="MutateAddNeuronProb")
    mutate_rem_link_prob: float = bounded(A["MutateRemLinkProb"], **PROB, help="MutateRemLinkProb")
    recurrent_prob: float = bounded(A["RecurrentProb"], **PROB, help="RecurrentProb")
    mutate_weights_prob: float = bounded(A["MutateWeightsProb"], **PROB, help="MutateWeightsProb")
    mutate_weights_severe_prob: float = bounded(A["MutateWeightsSevereProb"], **PROB, help="MutateWeightsSevereProb")
    weight_mutation_rate: float = bounded(A["WeightMutationRate"], **PROB, help="WeightMutationRate")
    weight_mutation_max_power: float = bounded(A["WeightMutationMaxPower"], ge=0.0, help="WeightMutationMaxPower")
    max_weight: float = bounded(A["MaxWeight"], gt=0.0, help="MaxWeight")
    elite_fraction: float = bounded(A["EliteFraction"], **PROB, help="EliteFraction")
    young_age_threshold: int = bounded(A["YoungAgeTreshold"], ge=0, help="YoungAgeTreshold")
    old_age_threshold: int = bounded(A["OldAgeTreshold"], ge=0, help="OldAgeTreshold")
    species_dropoff_age: int = bounded(A["SpeciesDropoffAge"], ge=0, help="SpeciesDropoffAge")
    kill_worst_species_each: int = bounded(A["KillWorstSpeciesEach"], ge=0, help="KillWorstSpeciesEach (MultiNEAT 0.12 never reads it)")
    kill_worst_age: int = bounded(A["KillWorstAge"], ge=0, help="KillWorstAge (MultiNEAT 0.12 never reads it)")
    weight_range: float = bounded(1.0, gt=0.0, help="initial weights uniform in [-r, r] (Population's randomization range)")
    activations: int = bounded(2, ge=1, help="Activate() calls per control step after Flush and Input (authors: 2)")
    fitness_offset: float = bounded(
        0.0, help="added to every fitness MultiNEAT sees; it treats fitness <= 0 as 1e-10 when sharing offspring",
    )
    closed_loop: bool = bounded(
        False, help="closed loop: the network also gets the controlled joints' positions (rad, m) every control step")
    network: str = bounded("numpy", choices=["numpy", "multineat"],
                           help="numpy: compiled arrays (tested equal to MultiNEAT's); multineat: its own NeuralNetwork")
    params: dict[str, Any] = bounded({}, help="any other MultiNEAT.Parameters field by its MultiNEAT name (overrides the authors' table)")
    seed: Optional[int] = bounded(None, ge=0, help="learner seed; null: the run's seed")
    development_mutation_rate: float = bounded(
        0.5, **PROB, help="development genes (development=evolved), MultiNEAT genome traits: each gene's "
        "probability of a perturbation when MultiNEAT mutates a baby's genome traits")
    development_mutation_max_power: float = bounded(
        0.1, gt=0.0, le=1.0, help="largest change of a development gene's perturbation (uniform in +-power, "
        "in stages; the gene is clamped to [0, 1])")

    def check(self, prefix: str) -> None:
        if self.max_species < self.min_species:
            raise ConfigError(f"{prefix}.max_species={self.max_species}: must be >= {prefix}.min_species={self.min_species}")
        for key in PARAMETERS.values():
            if key in self.params:
                name = next(k for k, v in PARAMETERS.items() if v == key)
                raise ConfigError(f"{prefix}.params.{key}: set it as {prefix}.{name}")
        for key, value in self.params.items():
            if not isinstance(value, (bool, int, float)):
                raise ConfigError(f"{prefix}.params.{key}={value}: must be a number or a boolean")
