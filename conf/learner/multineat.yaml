# The paper's learner: MultiNEAT 0.12 with the authors' parameters; see docs/learners.md.
# The learner applies the authors' whole table (plugins/multineat/authors.py) first; these keys
# (the same values) and params override it.
name: multineat
population: 50
min_species: 2
max_species: 7
dynamic_compatibility: true
compat_threshold: 2.0
survival_rate: 0.3
crossover_rate: 0.6
overall_mutation_rate: 0.1
mutate_add_link_prob: 0.5
mutate_add_neuron_prob: 0.5
mutate_rem_link_prob: 0.01
recurrent_prob: 0.1
mutate_weights_prob: 0.5
mutate_weights_severe_prob: 0.1
weight_mutation_rate: 0.9
weight_mutation_max_power: 1.0
max_weight: 10.0
elite_fraction: 0.02
young_age_threshold: 5
old_age_threshold: 30
species_dropoff_age: 50
kill_worst_species_each: 20   # never read by MultiNEAT 0.12
kill_worst_age: 40           # never read by MultiNEAT 0.12
weight_range: 1.0       # initial weights uniform in [-1, 1]
activations: 2          # Flush, Input, then Activate twice per control step
fitness_offset: 0.0     # added to fitness for MultiNEAT (it treats fitness <= 0 as 1e-10)
network: numpy          # numpy (compiled, tested equal) | multineat (its own NeuralNetwork)
params: {}              # any other MultiNEAT.Parameters field (overrides the table), e.g. +learner.params.OldAgePenalty=0.5
seed: null              # null: the run's seed
