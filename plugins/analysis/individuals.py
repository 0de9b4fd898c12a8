"""A run's individuals drawn: the best individual's lineage, its network, the species over time.

All three come from the run's individuals.parquet (:mod:`morphdev.individuals`), read with
pyarrow (:func:`morphdev.individuals.read_table`: a finished run's file, or the parts of a
run still running). ``python -m morphdev.lineage <run>`` and the paper analyzer draw them.

- Lineage: the best individual of the run (highest fitness in any generation; the earliest
  on a tie) and its ancestry back to generation 0, following at each birth the fitter parent
  (its fitness in its last generation before the birth). Each ancestor is drawn over the
  generations it lived (an elite is carried over with its id), coloured by its species, over
  the population's best and median. CMA-ES has no parents: :func:`no_lineage` says so.
- Network: the best individual's NEAT or MultiNEAT network. Inputs on the left (sine, bias,
  then the joints fed back in closed loop), hidden neurons in columns by their depth from the
  inputs, outputs on the right named by the joints they drive; a link's width is its weight's
  size, its colour the weight's sign (red +, blue -), a recurrent link is dashed and curved.
  Drawn with networkx and matplotlib (no system library needed).
- Species: a stacked area of each species' size per generation.

matplotlib and networkx are imported when a figure is drawn.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

LINEAGE, NETWORK, SPECIES = "lineage", "network", "species"
INPUT_NAMES = ("sine", "bias")


@dataclass
class Ancestor:
    """One individual of the lineage: its id, species and fitness in each generation it lived."""

    id: int
    generations: list[int]
    fitness: list[float]
    species: int | None
    parents: list[int] | None


def columns(tbl, names: tuple = ("generation", "id", "parents", "species", "fitness")) -> dict:
    """The table's columns as Python lists."""
    return {n: tbl.column(n).to_pylist() for n in names}


def best_row(cols: dict) -> int:
    """The row of the run's best individual: the highest fitness, the earliest on a tie."""
    fit = np.asarray(cols["fitness"], dtype=float)
    return int(np.flatnonzero(fit == np.nanmax(fit))[0])


def lineage(cols: dict) -> list[Ancestor]:
    """The best individual and its ancestors, latest first, back to an individual with no
    parents (generation 0's) or unknown ones (None)."""
    lived: dict[int, list[int]] = {}
    for i, k in enumerate(cols["id"]):
        lived.setdefault(k, []).append(i)
    chain: list[Ancestor] = []
    k = cols["id"][best_row(cols)]
    seen = set()
    while k is not None and k in lived and k not in seen:
        seen.add(k)
        rows = lived[k]
        first = rows[0]
        parents = cols["parents"][first]
        chain.append(Ancestor(k, [cols["generation"][i] for i in rows], [cols["fitness"][i] for i in rows],
                              cols["species"][first], parents))
        born = cols["generation"][first]
        k = _fitter(parents or [], born, lived, cols)
    return chain


def _fitter(parents: list[int], born: int, lived: dict, cols: dict) -> int | None:
    """Of ``parents``, the one with the higher fitness in its last generation before ``born``."""
    best, value = None, -np.inf
    for p in parents:
        before = [i for i in lived.get(p, []) if cols["generation"][i] < born]
        if before and cols["fitness"][before[-1]] > value:
            best, value = p, cols["fitness"][before[-1]]
    return best


def no_lineage(learner: str, parents: str) -> str | None:
    """The one line said instead of a lineage when the run's individuals have no parents."""
    if parents == "none":
        return (f"learner {learner}: no lineage; it samples every generation from its search distribution, "
                "so no individual has parents")
    if parents == "unknown":
        return f"learner {learner}: no lineage; it does not report its individuals' parents"
    return None


def lineage_figure(cols: dict, chain: list[Ancestor], parents: str, title: str = ""):
    """The lineage over the population's best and median fitness per generation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gens = np.asarray(cols["generation"])
    fit = np.asarray(cols["fitness"], dtype=float)
    xs = np.unique(gens)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(xs, [fit[gens == g].max() for g in xs], color="#e8b27a", lw=1, label="population best")
    ax.plot(xs, [np.median(fit[gens == g]) for g in xs], color="0.85", lw=1, ls="--", label="population median")
    colours = _species_colours([a.species for a in chain])
    for child, parent in zip(chain, chain[1:]):  # the birth: parent's last generation before it -> child's first
        before = [(g, f) for g, f in zip(parent.generations, parent.fitness) if g < child.generations[0]]
        if before:
            ax.plot([before[-1][0], child.generations[0]], [before[-1][1], child.fitness[0]], color="0.2", lw=0.7,
                     ls=":")
    for a in chain:
        ax.plot(a.generations, a.fitness, "-o", ms=2.5, lw=1.4, color=colours[a.species])
    best = chain[0]
    top = int(np.argmax(best.fitness))
    ax.plot([best.generations[top]], [best.fitness[top]], "*", ms=12, color="k",
            label=f"best individual (id {best.id}, {best.fitness[top]:.3f} m in generation {best.generations[top]})")
    ax.plot([], [], "-o", ms=2.5, color="0.3", label="ancestors over their lives (colour: species), births dotted")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness (m)")
    how = {"recorded": "parents recorded by the library", "derived": "parents derived from shared genes"}
    ax.set_title(title or f"lineage of the best individual: {len(chain)} ancestors ({how.get(parents, parents)})",
                 fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    return fig


def _species_colours(species: list) -> dict:
    import matplotlib

    cmap = matplotlib.colormaps["tab20"]
    order = sorted({s for s in species if s is not None})
    out = {s: cmap(i % 20) for i, s in enumerate(order)}
    out[None] = "0.3"
    return out


def species_sizes(cols: dict) -> tuple[list[int], list[int], np.ndarray]:
    """Generations, species ids (in order of appearance) and sizes [species, generation]."""
    gens = sorted(set(cols["generation"]))
    order = list(dict.fromkeys(s for s in cols["species"] if s is not None))
    g_index, s_index = {g: i for i, g in enumerate(gens)}, {s: i for i, s in enumerate(order)}
    sizes = np.zeros((len(order), len(gens)), dtype=int)
    for g, s in zip(cols["generation"], cols["species"]):
        if s is not None:
            sizes[s_index[s], g_index[g]] += 1
    return gens, order, sizes


def species_figure(cols: dict, title: str = ""):
    """A stacked area of each species' size per generation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gens, order, sizes = species_sizes(cols)
    colours = _species_colours(order)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.stackplot(gens, sizes, colors=[colours[s] for s in order], labels=[f"species {s}" for s in order],
                 linewidth=0.3, edgecolor="white")
    ax.set_xlim(gens[0], gens[-1] if len(gens) > 1 else gens[0] + 1)
    ax.set_ylim(0, sizes.sum(axis=0).max())
    ax.set_xlabel("generation")
    ax.set_ylabel("individuals")
    ax.set_title(title or f"species over generations ({len(order)} species)", fontsize=10)
    if len(order) <= 14:
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig


@dataclass
class Network:
    """A NEAT or MultiNEAT genome's network: nodes (id -> kind, label) and enabled links."""

    kinds: dict
    labels: dict
    links: list[tuple]  # (source, target, weight, recurrent)


def network(nodes: list[dict], links: list[dict], joints: list[str], closed_loop: bool = False) -> Network:
    """The network of a genome's ``nodes`` and ``links`` as individuals.parquet stores them
    (neat-python: node ``key``, links with ``enabled``, inputs the negative keys; MultiNEAT:
    neuron ``id`` and ``type``, links with ``recurrent``), outputs labelled by ``joints``."""
    input_names = list(INPUT_NAMES) + [f"q {j}" for j in joints] if closed_loop else list(INPUT_NAMES)
    kinds, labels = {}, {}
    if nodes and "type" in nodes[0]:  # MultiNEAT: every neuron is a gene, inputs first, bias last
        inputs = [n["id"] for n in nodes if n["type"] in ("input", "bias")]
        outputs = [n["id"] for n in nodes if n["type"] == "output"]
        hidden = [n["id"] for n in nodes if n["type"] not in ("input", "bias", "output")]
        ordered_inputs = inputs
        kept = [(lk["source"], lk["target"], lk["weight"], bool(lk.get("recurrent"))) for lk in links]
    else:  # neat-python: inputs are -1, -2, ... (not genes), outputs 0 .. n-1
        outputs = sorted(n["key"] for n in nodes if 0 <= n["key"] < len(joints))
        hidden = [n["key"] for n in nodes if n["key"] not in outputs]
        ordered_inputs = [-(i + 1) for i in range(len(input_names))]
        kept = [(lk["source"], lk["target"], lk["weight"], False) for lk in links if lk.get("enabled", True)]
    for i, k in enumerate(ordered_inputs):
        kinds[k], labels[k] = "input", input_names[i] if i < len(input_names) else f"in {i}"
    for i, k in enumerate(outputs):
        kinds[k], labels[k] = "output", joints[i] if i < len(joints) else f"out {i}"
    for k in hidden:
        kinds[k], labels[k] = "hidden", str(k)
    recurrent = _back_links([(s, t) for s, t, _, _ in kept], ordered_inputs)
    kept = [(s, t, w, r or (s, t) in recurrent or s == t) for s, t, w, r in kept]
    return Network(kinds, labels, kept)


def _back_links(edges: list[tuple], inputs: list) -> set:
    """The links that close a cycle in a depth-first walk from the inputs (recurrent links)."""
    out: dict = {}
    for s, t in edges:
        out.setdefault(s, []).append(t)
    back, state = set(), {}
    for root in [*inputs, *out]:
        if root in state:
            continue
        stack = [(root, iter(out.get(root, ())))]
        state[root] = 1  # on the walk's path
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = 2
                stack.pop()
            elif state.get(child) == 1:
                back.add((node, child))
            elif child not in state:
                state[child] = 1
                stack.append((child, iter(out.get(child, ()))))
    return back


def positions(net: Network) -> dict:
    """Node positions: inputs in column 0, hidden by their depth over the feed-forward links,
    outputs in the last column."""
    depth = {k: 0 for k, kind in net.kinds.items() if kind == "input"}
    forward = [(s, t) for s, t, _, r in net.links if not r]
    for _ in range(len(net.kinds)):  # longest path from an input, over an acyclic graph
        changed = False
        for s, t in forward:
            if s in depth and net.kinds.get(t) == "hidden" and depth.get(t, 0) < depth[s] + 1:
                depth[t], changed = depth[s] + 1, True
        if not changed:
            break
    last = max([d for k, d in depth.items() if net.kinds.get(k) == "hidden"] or [0]) + 1
    columns_: dict[int, list] = {}
    for k, kind in net.kinds.items():
        col = 0 if kind == "input" else last if kind == "output" else depth.get(k, 1)
        columns_.setdefault(col, []).append(k)
    pos = {}
    for col, keys in columns_.items():
        for i, k in enumerate(keys):
            pos[k] = (col, (len(keys) - 1) / 2 - i)
    return pos


def network_figure(net: Network, title: str = ""):
    """The network drawn with networkx and matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import networkx as nx

    graph = nx.DiGraph()
    graph.add_nodes_from(net.kinds)
    pos = positions(net)
    fig, ax = plt.subplots(figsize=(8, max(3.5, 0.45 * max(sum(k == kind for k in net.kinds.values())
                                                          for kind in ("input", "output", "hidden")))))
    colour = {"input": "#cfe8cf", "hidden": "#eeeeee", "output": "#fde2b8"}
    top = max([abs(w) for _, _, w, _ in net.links] or [1.0]) or 1.0
    for s, t, w, rec in net.links:
        if s not in pos or t not in pos:
            continue
        style = "arc3,rad=0.35" if rec else "arc3,rad=0.0"
        nx.draw_networkx_edges(graph, pos, edgelist=[(s, t)], ax=ax, width=0.4 + 3.6 * abs(w) / top,
                               edge_color="#c0392b" if w >= 0 else "#2e6fb7", style="dashed" if rec else "solid",
                               connectionstyle=style, arrows=True, arrowsize=8, node_size=260,
                               alpha=0.85)
    for kind, c in colour.items():
        keys = [k for k, v in net.kinds.items() if v == kind]
        nx.draw_networkx_nodes(graph, pos, nodelist=keys, node_color=c, edgecolors="0.3", node_size=260, ax=ax)
    for k, (x, y) in pos.items():  # inputs' and outputs' names beside them, hidden ids inside
        kind = net.kinds[k]
        dx, ha = {"input": (-0.08, "right"), "output": (0.08, "left")}.get(kind, (0.0, "center"))
        ax.text(x + dx, y, net.labels[k], ha=ha, va="center", fontsize=7 if kind != "hidden" else 6)
    xs = [x for x, _ in pos.values()]
    ax.set_xlim(min(xs) - 0.6, max(xs) + 0.6)
    n_rec = sum(r for *_, r in net.links)
    ax.set_title(title or f"network of the best individual: {len(net.kinds)} neurons, {len(net.links)} links "
                 f"({n_rec} recurrent, dashed); red +, blue -, width |weight|", fontsize=9)
    ax.axis("off")
    fig.tight_layout()
    return fig


def controlled_joints(run_dir: Path) -> tuple[list[str], bool]:
    """The names of the run's controlled joints (its controller's outputs, in order) and
    whether its controllers are closed loop, from the run's saved config."""
    from omegaconf import OmegaConf

    from morphdev.experiment import make_part, plan

    cfg = OmegaConf.load(Path(run_dir) / ".hydra" / "config.yaml")
    p = plan(cfg)
    body = make_part(p, "morphology", "morph").body(0.0)
    return [j.name for j in body.controlled], bool(getattr(p.configs["learner"], "closed_loop", False))


def best_genome(run_dir: Path, tbl, row: int) -> tuple[list, list] | None:
    """Row ``row``'s NEAT genome (nodes, links), from ``tbl`` or, for a table read without the
    genomes (the analyzer's query), from the run's file; None if the genome is not NEAT's."""
    if {"nodes", "links"} <= set(tbl.column_names):
        return tbl.column("nodes")[row].as_py(), tbl.column("links")[row].as_py()
    import pyarrow.compute as pc

    from morphdev.individuals import read_table

    try:
        full = read_table(run_dir, columns=["generation", "individual", "nodes", "links"])
    except (KeyError, ValueError):  # pyarrow: no such column
        return None
    g, i = tbl.column("generation")[row].as_py(), tbl.column("individual")[row].as_py()
    hit = full.filter(pc.and_(pc.equal(full["generation"], g), pc.equal(full["individual"], i)))
    return (hit.column("nodes")[0].as_py(), hit.column("links")[0].as_py()) if hit.num_rows else None


def draw_run(run_dir: Path, out_dir: Path, formats=("png",), dpi: int = 120, tbl=None,
             prefix: str = "") -> tuple[list[Path], list[str]]:
    """Draw ``run_dir``'s lineage, network and species figures into ``out_dir`` (file names
    ``<prefix>lineage.<fmt>`` ...); return the files and the lines said instead of a figure."""
    import matplotlib.pyplot as plt

    from morphdev.individuals import read_table

    run_dir, out_dir = Path(run_dir), Path(out_dir)
    tbl = read_table(run_dir) if tbl is None else tbl
    meta = {k.decode(): v.decode() for k, v in (tbl.schema.metadata or {}).items()}
    learner, parents = meta.get("learner", "?"), meta.get("parents", "unknown")
    cols = columns(tbl)
    out_dir.mkdir(parents=True, exist_ok=True)
    files, lines = [], []

    def save(fig, name: str) -> None:
        for fmt in formats:
            path = out_dir / f"{prefix}{name}.{fmt}"
            fig.savefig(path, dpi=dpi)
            files.append(path)
        plt.close(fig)

    said = no_lineage(learner, parents)
    if said:
        lines.append(said)
    else:
        save(lineage_figure(cols, lineage(cols), parents), LINEAGE)
    genome = best_genome(run_dir, tbl, best_row(cols))
    if genome is not None:
        nodes, links = genome
        try:
            joints, closed = controlled_joints(run_dir)
        except Exception as err:  # noqa: BLE001 - a run whose config no longer composes: number the outputs
            lines.append(f"network: joint names unknown ({type(err).__name__}: {str(err)[:80]}); outputs numbered")
            joints, closed = [], False
        save(network_figure(network(nodes, links, joints, closed)), NETWORK)
    else:
        lines.append(f"learner {learner}: no network figure; its genome is not a NEAT network")
    if any(s is not None for s in cols["species"]):
        save(species_figure(cols), SPECIES)
    else:
        lines.append(f"learner {learner}: no species figure; it has no species")
    return files, lines
