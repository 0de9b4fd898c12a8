"""The evaluation benchmark (issue 5): ``python -m benchmarks [--smoke]``; see run.py."""
