"""The authors' MultiNEAT parameters: every field their code sets, with its value.

The authors' code's values (docs/paper.md, "The learner's settings"), in that page's order.
:class:`~.learner.MultineatLearner` applies the whole table to a fresh
``MultiNEAT.Parameters`` first; the named config keys (:data:`~.config.PARAMETERS`) and
``learner.params`` are applied on top, so they override it. Fields the authors did not set
keep MultiNEAT 0.12's own defaults.

Three of these have no effect in MultiNEAT 0.12, whose evolution loop never reads them:
``KillWorstSpeciesEach``, ``KillWorstAge`` and ``DetectCompetetiveCoevolutionStagnation``
(tests/test_multineat.py shows a run is the same with or without them). ``StagnationDelta``
only gates the global-stagnation counter used by delta coding and phased search, both off.
"""
from __future__ import annotations

#: Every activation function's probability; the authors use the unsigned sigmoid only.
ACTIVATION_PROBABILITIES = {
    f"ActivationFunction_{name}_Prob": 1.0 if name == "UnsignedSigmoid" else 0.0
    for name in ("SignedSigmoid", "UnsignedSigmoid", "Tanh", "TanhCubic", "SignedStep", "UnsignedStep",
                 "SignedGauss", "UnsignedGauss", "Abs", "SignedSine", "UnsignedSine", "Linear")
}

#: MultiNEAT.Parameters field -> the authors' value (MultiNEAT spells "Treshold").
AUTHORS_PARAMETERS: dict[str, bool | int | float] = {
    "PopulationSize": 50,
    "DynamicCompatibility": True,
    "MinSpecies": 2,
    "MaxSpecies": 7,
    "InnovationsForever": True,
    "YoungAgeTreshold": 5,
    "YoungAgeFitnessBoost": 1.0,
    "SpeciesDropoffAge": 50,
    "StagnationDelta": 0.0,
    "OldAgeTreshold": 30,
    "OldAgePenalty": 1.0,
    "KillWorstAge": 40,
    "SurvivalRate": 0.3,
    "CrossoverRate": 0.6,
    "KillWorstSpeciesEach": 20,
    "OverallMutationRate": 0.1,
    "MultipointCrossoverRate": 0.5,
    "RouletteWheelSelection": False,
    "InterspeciesCrossoverRate": 0.001,
    "DetectCompetetiveCoevolutionStagnation": True,
    "RecurrentProb": 0.1,
    "SplitRecurrent": True,
    "MutateAddLinkProb": 0.5,
    "RecurrentLoopProb": 0.01,
    "MutateRemLinkProb": 0.01,
    "MutateAddNeuronProb": 0.5,
    "SplitLoopedRecurrent": False,
    "MutateAddLinkFromBiasProb": 0.0,
    "MutateRemSimpleNeuronProb": 0.0,
    "MutateWeightsProb": 0.5,
    "MutateWeightsSevereProb": 0.1,
    "WeightMutationRate": 0.9,
    "WeightMutationMaxPower": 1.0,
    "WeightReplacementMaxPower": 1.0,
    "MutateActivationAProb": 0.0,
    "MutateActivationBProb": 0.0,
    "ActivationAMutationMaxPower": 0.0,
    "ActivationBMutationMaxPower": 0.0,
    "TimeConstantMutationMaxPower": 0.0,
    "BiasMutationMaxPower": 1.0,
    "MutateNeuronTimeConstantsProb": 0.0,
    "MutateNeuronBiasesProb": 0.1,
    "MaxWeight": 10.0,
    "MinNeuronBias": -10.0,
    "MaxNeuronBias": 10.0,
    "EliteFraction": 0.02,
    "ExcessCoeff": 1.0,
    "DisjointCoeff": 1.0,
    "BiasDiffCoeff": 2.0,
    "CompatTreshold": 2.0,
    "WeightDiffCoeff": 2.0,
    "ActivationADiffCoeff": 0.0,
    "ActivationBDiffCoeff": 0.0,
    "TimeConstantDiffCoeff": 0.0,
    "CompatTresholdModifier": 0.1,
    "ActivationFunctionDiffCoeff": 0.0,
    "CompatTreshChangeInterval_Generations": 1,
    "MinActivationA": 1.0,
    "MaxActivationA": 1.0,
    "MinActivationB": 0.0,
    "MaxActivationB": 0.0,
    **ACTIVATION_PROBABILITIES,
}
