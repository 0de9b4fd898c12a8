# All at once: stage 0 before generation `at`, the final morphology from `at` on.
name: step
at: 60
