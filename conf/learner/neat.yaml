# NEAT on neat-python 2.0.0; defaults are the authors' MultiNEAT settings as far as
# neat-python expresses them (docs/learners.md has the mapping table).
name: neat
population: 50   # genomes per generation (PopulationSize)
activation: usigmoid   # hidden and output activation; usigmoid = 1/(1+exp(-x)), MultiNEAT's unsigned sigmoid
activations: 2   # synchronous activations per control step after a flush (authors: 2)
feed_forward: false   # False allows recurrent links (MultiNEAT RecurrentProb > 0)
compatibility_threshold: 2.0   # initial compatibility threshold (CompatTreshold)
dynamic_compatibility: true   # move the threshold to keep min..max species (DynamicCompatibility)
min_species: 2   # fewer species lower the threshold (MinSpecies)
max_species: 7   # more species raise the threshold (MaxSpecies)
compatibility_modifier: 0.1   # threshold step per generation (CompatTresholdModifier)
min_compatibility_threshold: 0.2   # threshold floor (MinCompatTreshold)
compatibility_disjoint_coefficient: 1.0   # DisjointCoeff/ExcessCoeff
compatibility_weight_coefficient: 2.0   # coefficient of the weight differences of matching links (WeightDiffCoeff) and the bias differences of matching nodes (BiasDiffCoeff)
survival_threshold: 0.3   # fraction of a species that may parent (SurvivalRate)
elitism: 1   # champions kept per species (EliteFraction 0.02 x 50 = 1)
min_species_size: 1   # smallest offspring share of a species (neat-python's default)
species_fitness_func: max   # species fitness for stagnation (MultiNEAT tracks the species' best)
max_stagnation: 50   # generations without improvement before a species dies (SpeciesDropoffAge)
species_elitism: 1   # best species never removed for stagnation
kill_worst_species_each: 0   # every N generations drop the worst old species; 0: never (MultiNEAT 0.12 never applies its KillWorstSpeciesEach)
kill_worst_age: 40   # only species at least this old are dropped (KillWorstAge)
reset_on_extinction: true   # start a new population if every species died
single_structural_mutation: true   # at most one structural mutation per child (MultiNEAT: one mutation per child)
conn_add_prob: 0.5   # MutateAddLinkProb
node_add_prob: 0.5   # MutateAddNeuronProb
conn_delete_prob: 0.01   # MutateRemLinkProb
node_delete_prob: 0.0   # MutateRemSimpleNeuronProb (MultiNEAT default 0)
weight_init_range: 1.0   # initial weights uniform in [-r, r] (authors: 1)
weight_mutate_rate: 0.9   # per-link perturbation probability (WeightMutationRate)
weight_mutate_power: 0.57735   # Gaussian std of a perturbation; 1/sqrt(3) = std of MultiNEAT's uniform +-WeightMutationMaxPower 1.0
weight_replace_rate: 0.1   # per-link re-draw probability (MutateWeightsSevereProb)
weight_max: 10.0   # weights clamped to [-max, max] (MaxWeight)
enabled_mutate_rate: 0.0   # per-link enable/disable flip (no MultiNEAT counterpart)
bias_mutate_rate: 0.0   # node bias mutation; 0: biases stay 0 (MultiNEAT's biases never reach its outputs)
bias_mutate_power: 0.5   # Gaussian std of a bias perturbation
bias_max: 10.0   # biases clamped to [-max, max]
