"""The evaluation benchmark: ``python -m benchmarks [--smoke]``; see run.py."""
