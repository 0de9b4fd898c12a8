"""``python -m benchmarks [--smoke]``: see :mod:`benchmarks.run`."""
from benchmarks.run import main

if __name__ == "__main__":
    main()
