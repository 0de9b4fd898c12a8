"""Settings of the MultiNEAT learner (``learner=multineat``), defaulting to the authors' values.

The defaults are the MultiNEAT parameters of the authors' code (spec/PAPER-PROTOCOL.md);
:data:`PARAMETERS` maps each key to its ``MultiNEAT.Parameters`` field. Any other field of
``MultiNEAT.Parameters`` can be set through ``params`` (e.g. ``+learner.params.TournamentSize=4``);
fields not set keep MultiNEAT 0.12's own defaults.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from morphdev.config import ConfigError, bounded

PROB = {"ge": 0.0, "le": 1.0}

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

    population: int = bounded(50, ge=2, help="PopulationSize (MultiNEAT's per-species rounding lets the actual size drift)")
    min_species: int = bounded(2, ge=1, help="MinSpecies")
    max_species: int = bounded(7, ge=1, help="MaxSpecies")
    dynamic_compatibility: bool = bounded(True, help="DynamicCompatibility")
    compat_threshold: float = bounded(2.0, gt=0.0, help="CompatTreshold (initial)")
    survival_rate: float = bounded(0.3, gt=0.0, le=1.0, help="SurvivalRate")
    crossover_rate: float = bounded(0.6, **PROB, help="CrossoverRate")
    overall_mutation_rate: float = bounded(0.1, **PROB, help="OverallMutationRate")
    mutate_add_link_prob: float = bounded(0.5, **PROB, help="MutateAddLinkProb")
    mutate_add_neuron_prob: float = bounded(0.5, **PROB, help="MutateAddNeuronProb")
    mutate_rem_link_prob: float = bounded(0.01, **PROB, help="MutateRemLinkProb")
    recurrent_prob: float = bounded(0.1, **PROB, help="RecurrentProb")
    mutate_weights_prob: float = bounded(0.5, **PROB, help="MutateWeightsProb")
    mutate_weights_severe_prob: float = bounded(0.1, **PROB, help="MutateWeightsSevereProb")
    weight_mutation_rate: float = bounded(0.9, **PROB, help="WeightMutationRate")
    weight_mutation_max_power: float = bounded(1.0, ge=0.0, help="WeightMutationMaxPower")
    max_weight: float = bounded(10.0, gt=0.0, help="MaxWeight")
    elite_fraction: float = bounded(0.02, **PROB, help="EliteFraction")
    young_age_threshold: int = bounded(5, ge=0, help="YoungAgeTreshold")
    old_age_threshold: int = bounded(30, ge=0, help="OldAgeTreshold")
    species_dropoff_age: int = bounded(50, ge=0, help="SpeciesDropoffAge")
    kill_worst_species_each: int = bounded(20, ge=0, help="KillWorstSpeciesEach")
    kill_worst_age: int = bounded(40, ge=0, help="KillWorstAge")
    weight_range: float = bounded(1.0, gt=0.0, help="initial weights uniform in [-r, r] (Population's randomization range)")
    activations: int = bounded(2, ge=1, help="Activate() calls per control step after Flush and Input (authors: 2)")
    fitness_offset: float = bounded(
        0.0, help="added to every fitness MultiNEAT sees; it treats fitness <= 0 as 1e-10 when sharing offspring",
    )
    network: str = bounded("numpy", choices=["numpy", "multineat"],
                           help="numpy: compiled arrays (tested equal to MultiNEAT's); multineat: its own NeuralNetwork")
    params: dict[str, Any] = bounded({}, help="any other MultiNEAT.Parameters field by its MultiNEAT name")
    seed: Optional[int] = bounded(None, ge=0, help="learner seed; null: the run's seed")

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
