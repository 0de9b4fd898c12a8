"""pycma's ``CMAEvolutionStrategy`` state as JSON-compatible plain data, and back.

pycma keeps its state in plain attributes (mean, sigma, C/B/D, the evolution paths pc/ps,
counters, recombination weights, fitness history, best solution ...), spread over a few
helper objects (``sm`` the sampler, ``adapt_sigma``, ``sp`` the parameters, ``best``, ...),
with some arrays shared between them (``es.C is es.sm.C``). :func:`encode` walks that object
graph and writes every number, array and string, keeping the sharing as references;
:func:`restore` writes them back into a freshly constructed strategy built from the same
config. Nothing is pickled: objects are rebuilt only for classes of the ``cma`` package, and
callables, options, loggers and timers are not stored (the fresh strategy's own are kept:
they follow from the config).
"""
from __future__ import annotations

import importlib
import math
from typing import Any

import numpy as np

# Attributes rebuilt from the config, not state: options, the logger, wall-clock timers.
SKIP = frozenset({"opts", "inopts", "inputargs", "_es_opts", "logger", "timer", "timer_all", "timer_plot"})
_SKIPPED = object()


def _float(v: float) -> Any:
    return v if math.isfinite(v) else {"__float__": repr(v)}


def _unfloat(v: Any) -> float:
    return float(v["__float__"]) if isinstance(v, dict) else float(v)


def _cma_class(obj: Any) -> bool:
    return type(obj).__module__.split(".")[0] == "cma"


def encode(es: Any) -> Any:
    """The state of ``es`` as plain data (dicts, lists, numbers, strings)."""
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
        if isinstance(v, range):  # pycma keeps some index sets as ranges (small populations)
            return {"__range__": [v.start, v.stop, v.step]}
        if callable(v) and not _cma_class(v):
            return _SKIPPED
        if id(v) in memo:
            return {"__ref__": memo[id(v)]}
        memo[id(v)] = path
        keep.append(v)
        if isinstance(v, np.ndarray):
            if v.dtype == object:
                return {"__ndobj__": [enc(x, f"{path}[{i}]") for i, x in enumerate(v.ravel())], "shape": list(v.shape)}
            data = [_float(x) if isinstance(x, float) else x for x in v.ravel().tolist()]
            return {"__nd__": v.dtype.str, "shape": list(v.shape), "data": data}
        out: dict[str, Any] = {}
        if isinstance(v, dict):
            items = [[enc(k, f"{path}<key>"), enc(x, f"{path}[{k!r}]")] for k, x in dict.items(v)]
            out["items"] = [kv for kv in items if kv[0] is not _SKIPPED and kv[1] is not _SKIPPED]
        elif isinstance(v, (list, tuple)):
            out["list"] = [enc(x, f"{path}[{i}]") for i, x in enumerate(list(v) if isinstance(v, list) else v)]
            if any(x is _SKIPPED for x in out["list"]):
                return _SKIPPED
        if _cma_class(v):
            out["__cls__"] = f"{type(v).__module__}:{type(v).__qualname__}"
            attrs = {}
            for k, x in vars(v).items():
                if k in SKIP:
                    continue
                e = enc(x, f"{path}.{k}")
                if e is not _SKIPPED:
                    attrs[k] = e
            out["attrs"] = attrs
        elif isinstance(v, tuple):
            out["__tuple__"] = True
        elif not isinstance(v, (dict, list)):
            raise TypeError(f"cannot store {path}: {type(v).__module__}.{type(v).__name__}")
        if type(v) in (dict, list, tuple) or "__cls__" in out:
            return out
        raise TypeError(f"cannot store {path}: {type(v).__name__}")

    return enc(es, "es")


def restore(es: Any, data: Any) -> None:
    """Write ``encode``'s data back into ``es`` (a fresh strategy built from the same config)."""
    memo: dict[str, Any] = {}

    def dec(d: Any, current: Any, path: str) -> Any:
        if d is None or isinstance(d, (bool, int, str)):
            return d
        if isinstance(d, float):
            return d
        if isinstance(d, list):  # never produced by encode; guard against foreign data
            raise ValueError(f"bad CMA-ES state at {path}")
        if "__float__" in d:
            return _unfloat(d)
        if "__range__" in d:
            return range(*d["__range__"])
        if "__np__" in d:
            v = d["v"]
            return np.dtype(d["__np__"]).type(_unfloat(v) if isinstance(v, dict) else v)
        if "__ref__" in d:
            return memo[d["__ref__"]]
        if "__nd__" in d:
            dtype = np.dtype(d["__nd__"])
            flat = [_unfloat(x) if isinstance(x, dict) else x for x in d["data"]]
            value = np.array(flat, dtype=dtype).reshape(d["shape"])
            memo[path] = value
            return value
        if "__ndobj__" in d:
            value = np.empty(len(d["__ndobj__"]), dtype=object)
            memo[path] = value
            for i, x in enumerate(d["__ndobj__"]):
                value[i] = dec(x, None, f"{path}[{i}]")
            return value.reshape(d["shape"])
        if "__cls__" in d:
            module, qualname = d["__cls__"].split(":")
            if module.split(".")[0] != "cma":
                raise ValueError(f"bad CMA-ES state at {path}: class {d['__cls__']} is not pycma's")
            cls: Any = importlib.import_module(module)
            for part in qualname.split("."):
                cls = getattr(cls, part)
            obj = current if type(current) is cls else cls.__new__(cls)
        elif "items" in d:
            obj = {}
        elif d.get("__tuple__"):
            obj = None
        else:
            obj = []
        if obj is not None:
            memo[path] = obj
        if "items" in d:
            old = dict(dict.items(obj)) if isinstance(obj, dict) else {}
            pairs = [(dec(k, None, f"{path}<key>"), kv) for kv in d["items"] for k in [kv[0]]]
            new = {k: dec(kv[1], old.get(k), f"{path}[{k!r}]") for k, kv in pairs}
            # keep what encode skipped (callables) from the fresh object
            kept = {k: x for k, x in old.items() if k not in new and callable(x)}
            dict.clear(obj)  # dict's own methods: pycma's subclasses override item access
            dict.update(obj, {**kept, **new})
        if "list" in d:
            olds = list(current) if isinstance(current, (list, tuple)) else []
            items = [dec(x, olds[i] if i < len(olds) else None, f"{path}[{i}]") for i, x in enumerate(d["list"])]
            if obj is None:
                obj = tuple(items)
                memo[path] = obj
            else:
                list.__setitem__(obj, slice(None), items)
        for k, x in d.get("attrs", {}).items():
            setattr(obj, k, dec(x, getattr(obj, k, None), f"{path}.{k}"))
        return obj

    for k, x in data["attrs"].items():
        setattr(es, k, dec(x, getattr(es, k, None), f"es.{k}"))
    if not hasattr(es, "timer"):
        # pycma creates its wall-clock timer in the first ask(); a restored strategy past
        # iteration 0 needs one (it only feeds the display and the timeout stop).
        from cma.utilities.utils import ElapsedWCTime

        es.timer = ElapsedWCTime()
