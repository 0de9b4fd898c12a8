"""A pyribs scheduler's state (archives, emitters, their optimizers and random generators)
as JSON-compatible plain data, and back.

pyribs keeps its state in plain attributes of a few objects (the archive's ``ArrayStore``
of elites, each emitter's CMA-ES mean, step size, covariance and paths, counters, and a
``numpy.random.Generator`` per part), some shared (every emitter holds the scheduler's
archive). :func:`encode` walks that object graph and writes every number, array, string and
generator state, shared objects once (later as references); :func:`restore` writes them back
into a fresh scheduler built from the same config. Nothing is pickled: objects are created
only for classes of the ``ribs`` package, and what follows from the config (numpy dtypes,
the array namespace, CVT centroids' search trees) is not stored (the fresh scheduler's own
are kept).
"""
from __future__ import annotations

import importlib
import math
import types
from typing import Any

import numpy as np

_SKIPPED = object()
# Objects rebuilt from the config, never state: search trees over a CVT archive's centroids.
_DERIVED_MODULES = ("scipy", "sklearn")


def _float(v: float) -> Any:
    return v if math.isfinite(v) else {"__float__": repr(v)}


def _unfloat(v: Any) -> float:
    return float(v["__float__"]) if isinstance(v, dict) else float(v)


def _ribs_class(obj: Any) -> bool:
    """An object of a pyribs class, or of a subclass of one (this plugin's floored archives)."""
    return any(c.__module__.split(".")[0] == "ribs" for c in type(obj).__mro__)


def _derived(obj: Any) -> bool:
    return (isinstance(obj, (types.ModuleType, type, np.dtype)) or callable(obj) and not _ribs_class(obj)
            or type(obj).__module__.split(".")[0] in _DERIVED_MODULES)


def encode(root: Any) -> Any:
    """The state of ``root`` (a scheduler) as plain data."""
    memo: dict[int, str] = {}
    keep: list[Any] = []  # keeps encoded objects alive so that ids stay unique

    def enc(v: Any, path: str) -> Any:
        if v is None or isinstance(v, (bool, str)):
            return v
        if isinstance(v, np.generic):
            item = v.item()
            return {"__np__": v.dtype.str, "v": _float(item) if isinstance(item, float) else item}
        if isinstance(v, int):
            return v
        if isinstance(v, float):
            return _float(v)
        if _derived(v):
            return _SKIPPED
        if id(v) in memo:
            return {"__ref__": memo[id(v)]}
        memo[id(v)] = path
        keep.append(v)
        if isinstance(v, np.random.Generator):
            return {"__rng__": v.bit_generator.state}
        if isinstance(v, np.ndarray):
            if v.dtype == object:
                raise TypeError(f"cannot store {path}: an object array")
            data = [_float(x) if isinstance(x, float) else x for x in v.ravel().tolist()]
            return {"__nd__": v.dtype.str, "shape": list(v.shape), "data": data}
        if isinstance(v, dict):
            items = [[k, enc(x, f"{path}[{k!r}]")] for k, x in v.items()]
            if not all(isinstance(k, str) for k, _ in items):
                raise TypeError(f"cannot store {path}: a dict with keys other than strings")
            return {"items": [kv for kv in items if kv[1] is not _SKIPPED]}
        if isinstance(v, (list, tuple)):
            out = [enc(x, f"{path}[{i}]") for i, x in enumerate(v)]
            if any(x is _SKIPPED for x in out):
                raise TypeError(f"cannot store {path}: holds a callable or a module")
            return {"list": out, "tuple": isinstance(v, tuple)}
        if _ribs_class(v):
            attrs = {}
            for k, x in vars(v).items():
                e = enc(x, f"{path}.{k}")
                if e is not _SKIPPED:
                    attrs[k] = e
            return {"__cls__": f"{type(v).__module__}:{type(v).__qualname__}", "attrs": attrs}
        raise TypeError(f"cannot store {path}: {type(v).__module__}.{type(v).__name__}")

    return enc(root, "root")


def restore(root: Any, data: Any) -> None:
    """Write :func:`encode`'s data back into ``root`` (a fresh scheduler of the same config)."""
    memo: dict[str, Any] = {}

    def dec(d: Any, current: Any, path: str) -> Any:
        if d is None or isinstance(d, (bool, int, float, str)):
            return d
        if not isinstance(d, dict):
            raise ValueError(f"bad MAP-Elites state at {path}")
        if "__float__" in d:
            return _unfloat(d)
        if "__np__" in d:
            v = d["v"]
            return np.dtype(d["__np__"]).type(_unfloat(v) if isinstance(v, dict) else v)
        if "__ref__" in d:
            return memo[d["__ref__"]]
        if "__rng__" in d:
            rng = current if isinstance(current, np.random.Generator) else np.random.default_rng()
            rng.bit_generator.state = d["__rng__"]
            memo[path] = rng
            return rng
        if "__nd__" in d:
            flat = [_unfloat(x) if isinstance(x, dict) else x for x in d["data"]]
            value = np.array(flat, dtype=np.dtype(d["__nd__"])).reshape(d["shape"])
            memo[path] = value
            return value
        if "items" in d:
            old = current if isinstance(current, dict) else {}
            value = dict(old)  # keeps what encode skipped (dtypes) from the fresh object
            memo[path] = value
            for k, x in d["items"]:
                value[k] = dec(x, old.get(k), f"{path}[{k!r}]")
            return value
        if "list" in d:
            olds = list(current) if isinstance(current, (list, tuple)) else []
            items = [dec(x, olds[i] if i < len(olds) else None, f"{path}[{i}]") for i, x in enumerate(d["list"])]
            value = tuple(items) if d.get("tuple") else items
            memo[path] = value
            return value
        if "__cls__" in d:
            if current is not None and d["__cls__"] == f"{type(current).__module__}:{type(current).__qualname__}":
                obj = current  # the fresh scheduler's own object of that class
            else:  # one the saved run made since (an emitter's restarted optimizer): pyribs' classes only
                module, qualname = d["__cls__"].split(":")
                if module.split(".")[0] != "ribs":
                    raise ValueError(f"bad MAP-Elites state at {path}: class {d['__cls__']} is not pyribs'")
                cls: Any = importlib.import_module(module)
                for part in qualname.split("."):
                    cls = getattr(cls, part)
                obj = cls.__new__(cls)
            memo[path] = obj
            for k, x in d["attrs"].items():
                setattr(obj, k, dec(x, getattr(obj, k, None), f"{path}.{k}"))
            return obj
        raise ValueError(f"bad MAP-Elites state at {path}")

    if data.get("__cls__", "").split(":")[-1] != type(root).__qualname__:
        raise ValueError(f"MAP-Elites state of a {data.get('__cls__')}; this is a {type(root).__qualname__}")
    dec(data, root, "root")
