"""The paper's claims (docs/paper.md, "What the paper reports") checked on this data.

Every verdict is one of: ``holds`` (significant in the paper's direction, or the described
pattern is there), ``fails`` (significant against it, or the pattern is not there),
``not significant`` (the direction may match, p >= alpha), ``cannot tell: <why>`` (the
design could not have decided it whatever the runs did: too few runs per group for the test
to reach p < alpha, a growth setting that does not end within the run's generations, a
single growth setting to rank), ``no data`` (the design lacks the morphology or setting).
Directional tests are two-sided Mann-Whitney U; the direction is A12.
"""
from __future__ import annotations

import math

import numpy as np

from .stats import compare, smallest_p, spearman

CLAIM_FIELDS = ["claim", "paper", "this data", "verdict"]
CANNOT = "cannot tell"


def _fmt(x: float) -> str:
    return "nan" if x != x else f"{x:.3g}"


def directional(p: float, a12: float, alpha: float) -> str:
    """holds / fails / not significant for 'the first sample beats the second'."""
    if p != p:
        return "no data"
    if p < alpha:
        return "holds" if a12 > 0.5 else "fails"
    return "not significant"


def unreachable(n1: int, n2: int, alpha: float) -> str | None:
    """Why a test of ``n1`` against ``n2`` runs can never give p < alpha; None if it can."""
    p = smallest_p(n1, n2)
    if p != p or p < alpha:
        return None
    sizes = f"n = {n1} per group" if n1 == n2 else f"n = {n1} and {n2}"
    return f"the design cannot reach p < {alpha:g} ({sizes})"


def cannot_tell(reasons) -> str:
    """``cannot tell: <reason>; <reason>`` (each reason once, in order)."""
    return f"{CANNOT}: " + "; ".join(dict.fromkeys(reasons))


def _combine(verdicts: list[str]) -> str:
    """One verdict for a claim made of parts: any part missing or failing decides it; a part the
    design cannot decide makes the claim undecidable before a merely non-significant one."""
    if not verdicts or "no data" in verdicts:
        return "no data"
    if "fails" in verdicts:
        return "fails"
    undecided = [v.split(": ", 1)[1] for v in verdicts if v.startswith(CANNOT)]
    if undecided:
        return cannot_tell(undecided)
    return "not significant" if "not significant" in verdicts else "holds"


class Claims:
    """Builds the claims table from the stats rows, the end-of-development rows and the finals.

    ``generations`` maps (morph, until) to the fewest generations of the setting's complete
    runs: a setting whose growth does not end within them cannot answer a claim about it.
    """

    def __init__(self, stats: list[dict], finals: dict, end_rows: list[dict], reference: int, alpha: float,
                 similar_pct: float, generations: dict | None = None):
        self.stats = {(r["morph"], r["until"]): r for r in stats}
        self.finals = finals  # (morph, until) -> np.array of final values (complete runs)
        self.end = end_rows
        self.reference, self.alpha, self.similar_pct = reference, alpha, similar_pct
        self.generations = generations or {}

    def rows(self) -> list[dict]:
        return [
            self._beats("quadruped", 60, "p = 0.00238"),
            self._beats("quadruped", 80, "p = 0.01988"),
            self._others_not_better("quadruped", {60, 80}),
            self._beats("hexapod", 20, "p = 0.01221"),
            self._best_setting("hexapod", 100, "highest median at G = 100"),
            self._not_differs("hexapod", [100], "hexapod: G = 100 not significant", "p > 0.05"),
            self._not_differs("octopod", None, "octopod: no G differs from the reference", "p > 0.05 (the best, G = 100: p = 0.596)"),
            self._best_setting("octopod", 100, "the best is G = 100"),
            self._absolute_order(["quadruped", "hexapod", "octopod"]),
            self._relative_similar(),
            self._spread_grows(),
        ]

    def _row(self, morph: str, until: int) -> dict | None:
        return self.stats.get((morph, until))

    def _growth(self, morph: str) -> list[int]:
        return sorted(u for m, u in self.stats if m == morph and u != self.reference)

    def _unfinished(self, morph: str, until: int) -> str | None:
        """Why setting ``until`` says nothing about growth that ends at G: it does not end in time."""
        gens = self.generations.get((morph, until))
        if gens is not None and until != self.reference and gens <= until:
            return f"growth until G = {until} does not end within the {gens} generations"
        return None

    def _undecidable(self, morph: str, until: int) -> str | None:
        """Why the test of ``until`` against the reference cannot decide anything, or None."""
        n = self._row(morph, until)["n"], self._row(morph, self.reference)["n"]
        reasons = [why for why in (self._unfinished(morph, until), unreachable(*n, self.alpha)) if why]
        return "; ".join(reasons) or None

    def _beats(self, morph: str, until: int, paper: str) -> dict:
        claim = f"{morph}: growth until G = {until} beats the reference"
        row = self._row(morph, until)
        if row is None or self._row(morph, self.reference) is None:
            return {"claim": claim, "paper": paper, "this data": "not in this design", "verdict": "no data"}
        if not row["n"] or not self._row(morph, self.reference)["n"]:  # a design still running
            which = "this G" if not row["n"] else "the reference"
            return {"claim": claim, "paper": paper, "this data": f"no complete run of {which} yet", "verdict": "no data"}
        found = (f"p = {_fmt(row['p'])} (Holm {_fmt(row['p_holm'])}), A12 = {_fmt(row['a12'])}, "
                 f"median {_fmt(row['median'])} vs {_fmt(self._row(morph, self.reference)['median'])}")
        verdict = directional(row["p"], row["a12"], self.alpha)
        why = self._undecidable(morph, until)
        if verdict != "no data" and why:
            verdict = cannot_tell([why])
        return {"claim": claim, "paper": paper, "this data": found, "verdict": verdict}

    def _others_not_better(self, morph: str, claimed: set[int]) -> dict:
        claim = f"{morph}: other G worse or not significant"
        others = [u for u in self._growth(morph) if u not in claimed]
        if not others or self._row(morph, self.reference) is None:
            return {"claim": claim, "paper": "p > 0.05", "this data": "not in this design", "verdict": "no data"}
        parts, better, undecided = [], [], []
        for u in others:
            r = self._row(morph, u)
            parts.append(f"G={u}: p = {_fmt(r['p'])}, A12 = {_fmt(r['a12'])}")
            if self._unfinished(morph, u):
                undecided.append(self._unfinished(morph, u))
            elif directional(r["p"], r["a12"], self.alpha) == "holds":
                better.append(u)
            elif self._undecidable(morph, u):
                undecided.append(self._undecidable(morph, u))
        # one significantly better G refutes it; "holds" needs every G to have been able to be better
        verdict = "fails" if better else (cannot_tell(undecided) if undecided else "holds")
        return {"claim": claim, "paper": "p > 0.05", "this data": "; ".join(parts), "verdict": verdict}

    def _best_setting(self, morph: str, until: int, text: str) -> dict:
        claim = f"{morph}: {text}"
        growth = [u for u in self._growth(morph) if self._row(morph, u)["n"]]
        if until not in growth:
            found = "no complete run of this G yet" if until in self._growth(morph) else "not in this design"
            return {"claim": claim, "paper": f"G = {until}", "this data": found, "verdict": "no data"}
        best = max(growth, key=lambda u: self._row(morph, u)["median"])
        found = f"highest median at G = {best} ({_fmt(self._row(morph, best)['median'])}) among G = {growth}"
        undecided = [why for u in growth if (why := self._unfinished(morph, u))]
        if len(growth) == 1:
            undecided.append(f"G = {until} is the only growth setting")
        verdict = cannot_tell(undecided) if undecided else ("holds" if best == until else "fails")
        return {"claim": claim, "paper": f"G = {until}", "this data": found, "verdict": verdict}

    def _not_differs(self, morph: str, settings: list[int] | None, claim: str, paper: str) -> dict:
        settings = self._growth(morph) if settings is None else [u for u in settings if self._row(morph, u)]
        if not settings or self._row(morph, self.reference) is None:
            return {"claim": claim, "paper": paper, "this data": "not in this design", "verdict": "no data"}
        ps = {u: self._row(morph, u)["p"] for u in settings}
        found = "; ".join(f"G={u}: p = {_fmt(p)}" if self._row(morph, u)["n"] else f"G={u}: no complete run yet"
                          for u, p in ps.items())
        if any(p != p for p in ps.values()):
            return {"claim": claim, "paper": paper, "this data": found, "verdict": "no data"}
        differs = [u for u, p in ps.items() if p < self.alpha and not self._unfinished(morph, u)]
        # "no G differs" holds only where each G could have differed
        undecided = [why for u in settings if (why := self._undecidable(morph, u))]
        verdict = "fails" if differs else (cannot_tell(undecided) if undecided else "holds")
        return {"claim": claim, "paper": paper, "this data": found, "verdict": verdict}

    def _absolute_order(self, order: list[str]) -> dict:
        claim = "absolute final fitness: " + " > ".join(order)
        pooled = {m: np.concatenate([v for (mm, _), v in self.finals.items() if mm == m] or [np.array([])])
                  for m in order}
        present = [m for m in order if pooled[m].size]
        if len(present) < 2:
            return {"claim": claim, "paper": "Fig. 3, Fig. 4 left", "this data": "fewer than 2 morphologies",
                    "verdict": "no data"}
        parts, verdicts = [], []
        for a, b in zip(present, present[1:]):
            c = compare(pooled[a], pooled[b])
            parts.append(f"{a} vs {b} (all settings pooled): medians {_fmt(np.median(pooled[a]))} vs "
                         f"{_fmt(np.median(pooled[b]))}, p = {_fmt(c.p)}, A12 = {_fmt(c.a12)}")
            verdict = directional(c.p, c.a12, self.alpha)
            why = unreachable(pooled[a].size, pooled[b].size, self.alpha)
            verdicts.append(cannot_tell([why]) if why and verdict == "not significant" else verdict)
        return {"claim": claim, "paper": "Fig. 3, Fig. 4 left", "this data": "; ".join(parts),
                "verdict": _combine(verdicts)}

    def _relative_similar(self) -> dict:
        claim = "relative fitness at the end of development: medians similar across morphologies"
        paper = "max difference 9.5274 % (G = 80)"
        by = {}
        for r in self.end:
            if not math.isnan(r["relative_pct"]):
                by.setdefault(r["until"], {}).setdefault(r["morph"], []).append(r["relative_pct"])
        diffs = {u: max(np.median(v) for v in ms.values()) - min(np.median(v) for v in ms.values())
                 for u, ms in by.items() if len(ms) >= 2}
        if not diffs:
            return {"claim": claim, "paper": paper, "this data": "fewer than 2 morphologies", "verdict": "no data"}
        worst = max(diffs, key=diffs.get)
        found = (f"max difference of medians {diffs[worst]:.4g} % (G = {worst}); "
                 f"threshold {self.similar_pct:g} %")
        return {"claim": claim, "paper": paper, "this data": found,
                "verdict": "holds" if diffs[worst] <= self.similar_pct else "fails"}

    def _too_few_settings(self, ended: dict) -> dict:
        """Why the spread trend cannot be read: it needs, for a morphology, two growth settings
        (G > 0) whose development ends within the runs; how many each morphology has."""
        morphs = list(dict.fromkeys([*(m for m, _ in self.stats), *ended]))
        parts = []
        for morph in morphs:
            done = sorted(ended.get(morph, {}))
            late = [u for u in self._growth(morph) if u not in done]
            text = f"{morph}: {len(done)} growth setting{'s' if len(done) != 1 else ''}"
            text += f" (G = {', '.join(map(str, done))})" if done else ""
            text += " ending within the runs"
            if late:
                text += f", G = {', '.join(map(str, late))} after the last generation"
            parts.append(text)
        need = f"the trend needs 2 for one morphology (the reference G = {self.reference} has no end of development)"
        if not any(self._growth(m) for m in morphs):
            return {"this data": f"no growth setting, only the reference G = {self.reference}", "verdict": "no data"}
        return {"this data": "; ".join(parts) + f"; {need}",
                "verdict": cannot_tell(["fewer than 2 growth settings to rank"])}

    def _spread_grows(self) -> dict:
        claim = "spread of fitness grows as growth gets slower, most for the quadruped"
        paper = "Fig. 4 left"
        by = {}
        for r in self.end:
            by.setdefault(r["morph"], {}).setdefault(r["until"], []).append(r["best_at_end"])
        parts, verdicts, rise = [], [], {}
        for morph, cells in by.items():
            gs = sorted(cells)
            if len(gs) < 2:
                continue
            iqr = [float(np.subtract(*np.percentile(cells[g], [75, 25]))) for g in gs]
            rho, p = spearman(gs, iqr)
            rise[morph] = iqr[-1] - iqr[0]
            test = f"Spearman rho {_fmt(rho)}, p {_fmt(p)}" if rho == rho else f"{len(gs)} settings: no rank test"
            parts.append(f"{morph}: IQR " + ", ".join(f"G={g} {v:.3g}" for g, v in zip(gs, iqr)) + f" ({test})")
            single = [g for g in gs if len(cells[g]) < 2]
            if single:  # one run has no spread: its IQR is 0 whatever the run did
                verdicts.append(cannot_tell([f"{morph}: one run at G = {', '.join(map(str, single))}, no spread"]))
            elif rho != rho:
                verdicts.append("holds" if rise[morph] > 0 else "fails")
            elif rho <= 0:
                verdicts.append("fails")
            else:
                verdicts.append("holds" if p < self.alpha else "not significant")
        if not verdicts:
            return {"claim": claim, "paper": paper, **self._too_few_settings(by)}
        verdict = _combine(verdicts)
        if len(rise) >= 2 and "quadruped" in rise and max(rise, key=rise.get) != "quadruped":
            verdict = "fails"
            parts.append(f"largest rise: {max(rise, key=rise.get)}")
        return {"claim": claim, "paper": paper, "this data": "; ".join(parts), "verdict": verdict}
