"""``python -m morphdev.plugins``: every registered plugin by kind and name, and who provides it."""
from __future__ import annotations

import sys

from .registry import get_plugin_manager, get_registry


def main() -> int:
    registry = get_registry()
    rows = [(e.kind, e.name, e.plugin, e.distribution) for e in registry.entries()]
    header = ("kind", "name", "plugin", "distribution")
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(4)]
    for r in [header, *rows]:
        print("  ".join(str(v).ljust(w) for v, w in zip(r, widths)).rstrip())
    failed = {**get_plugin_manager().failed, **registry.failed}
    for name, why in failed.items():
        print(f"failed to load: {name}: {why}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
