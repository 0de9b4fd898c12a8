"""neat-python objects <-> plain data (JSON), without pickle.

neat-python 2.0.0 checkpoints with pickle, and pickling its config consumes a node id
(``DefaultGenomeConfig.__getstate__`` takes ``next()`` of the live node counter to store it),
so a pickled run diverges from an unpickled one. Here every
piece of state is read into lists and dicts, and counters are read by taking their next
value and putting a fresh counter starting at that same value back in place: the live
objects continue exactly as if nothing had been read.

Dict orders are kept (lists in insertion order): neat-python's random choices iterate
over ``genome.nodes`` and ``genome.connections``, so order is part of the state.
"""
from __future__ import annotations

import itertools
import operator
from typing import Any


def peek_counter(obj: Any, attr: str) -> int | None:
    """The next value of the ``itertools.count`` at ``obj.attr``, leaving it unconsumed."""
    counter = getattr(obj, attr)
    if counter is None:
        return None
    value = next(counter)
    setattr(obj, attr, itertools.count(value))
    return value


def set_counter(obj: Any, attr: str, value: int | None) -> None:
    setattr(obj, attr, None if value is None else itertools.count(value))


def _gene_attrs(gene) -> dict:
    return dict(zip(gene_fields(type(gene)), _values(gene)))


def genome_to_data(genome, enabled_only: bool = False) -> dict:
    """A genome as plain data: nodes and connections in their dict order, and its fitness."""
    nodes = [{"key": k, **_gene_attrs(n)} for k, n in genome.nodes.items()]
    conns = []
    for (i, o), c in genome.connections.items():
        if enabled_only and not c.enabled:
            continue
        conns.append({"in": i, "out": o, "innovation": c.innovation, **_gene_attrs(c)})
    return _with_development({"key": genome.key, "fitness": genome.fitness, "nodes": nodes, "connections": conns},
                             genome)


def _with_development(data: dict, genome) -> dict:
    """``data`` with the genome's development genes (``development``), if it carries some:
    a genome of a run without them is written as before they existed."""
    genes = getattr(genome, "development", None)  # a library genome has none
    if genes:
        data["development"] = list(genes)
    return data


def genome_from_data(data: dict, genome_config):
    """Rebuild a neat-python genome (of the config's types) from :func:`genome_to_data`."""
    from .genes import Genome

    genome = Genome(data["key"])
    genome.fitness = data["fitness"]
    node_type = genome_config.node_gene_type
    conn_type = genome_config.connection_gene_type
    for nd in data["nodes"]:
        node = node_type(nd["key"])
        for a in node._gene_attributes:
            setattr(node, a.name, nd[a.name])
        genome.nodes[nd["key"]] = node
    for cd in data["connections"]:
        key = (cd["in"], cd["out"])
        conn = conn_type(key, innovation=cd["innovation"])
        for a in conn._gene_attributes:
            setattr(conn, a.name, cd[a.name])
        genome.connections[key] = conn
    genome.development = [float(v) for v in data.get("development", ())]
    return genome


_READERS: dict = {}


def _values(gene) -> tuple:
    """A gene's attribute values in its type's ``_gene_attributes`` order (one C call)."""
    kind = type(gene)
    read = _READERS.get(kind)
    if read is None:
        getter = operator.attrgetter(*gene_fields(kind))
        read = _READERS[kind] = getter if len(kind._gene_attributes) > 1 else (lambda g: (getter(g),))
    return read(gene)


def gene_fields(gene_type) -> list[str]:
    """The attribute names a row of :func:`genome_to_rows` holds after the gene's key."""
    return [a.name for a in gene_type._gene_attributes]


def genome_to_rows(genome) -> dict:
    """A genome for a checkpoint: :func:`genome_to_data`'s content with each gene one list
    (a node ``[key, *attributes]``, a connection ``[in, out, innovation, *attributes]``,
    attributes in :func:`gene_fields` order). A checkpoint holds the whole population every
    generation; lists cost less to build and to encode than a dict per gene."""
    return _with_development({
        "key": genome.key, "fitness": genome.fitness,
        "nodes": [[k, *_values(n)] for k, n in genome.nodes.items()],
        "connections": [[i, o, c.innovation, *_values(c)] for (i, o), c in genome.connections.items()],
    }, genome)


def genome_from_rows(data: dict, genome_config):
    """Rebuild a neat-python genome (of the config's types) from :func:`genome_to_rows`."""
    from .genes import Genome

    genome = Genome(data["key"])
    genome.fitness = data["fitness"]
    node_type, conn_type = genome_config.node_gene_type, genome_config.connection_gene_type
    node_fields, conn_fields = gene_fields(node_type), gene_fields(conn_type)
    for key, *values in data["nodes"]:
        node = node_type(key)
        for name, v in zip(node_fields, values, strict=True):
            setattr(node, name, v)
        genome.nodes[key] = node
    for i, o, innovation, *values in data["connections"]:
        conn = conn_type((i, o), innovation=innovation)
        for name, v in zip(conn_fields, values, strict=True):
            setattr(conn, name, v)
        genome.connections[(i, o)] = conn
    genome.development = [float(v) for v in data.get("development", ())]
    return genome


def species_to_data(species_set, population: dict, genome_data=genome_to_data) -> dict:
    """The species set: species (members, representative, history) and the id counter;
    ``genome_data`` encodes a representative that is not in the population."""
    out = []
    for sid, s in species_set.species.items():
        rep = s.representative
        entry = {
            "key": s.key,
            "created": s.created,
            "last_improved": s.last_improved,
            "fitness": s.fitness,
            "adjusted_fitness": s.adjusted_fitness,
            "fitness_history": list(s.fitness_history),
            "members": list(s.members),
            "representative": None if rep is None else rep.key,
        }
        # Normally the representative is a member of the current population; if not, keep
        # the genome itself so speciation distances stay the same.
        if rep is not None and population.get(rep.key) is not rep:
            entry["representative_genome"] = genome_data(rep)
        out.append(entry)
    return {
        "next_key": peek_counter(species_set, "indexer"),
        "species": out,
        "genome_to_species": [[g, s] for g, s in species_set.genome_to_species.items()],
    }


def species_from_data(data: dict, species_set, population: dict, genome_config,
                      genome_from=genome_from_data) -> None:
    """Restore :func:`species_to_data` into an existing ``DefaultSpeciesSet`` (``genome_from``
    decodes what its ``genome_data`` encoded)."""
    from neat.species import Species

    species_set.species = {}
    for entry in data["species"]:
        s = Species(entry["key"], entry["created"])
        s.last_improved = entry["last_improved"]
        s.fitness = entry["fitness"]
        s.adjusted_fitness = entry["adjusted_fitness"]
        s.fitness_history = list(entry["fitness_history"])
        s.members = {gid: population[gid] for gid in entry["members"]}
        if "representative_genome" in entry:
            s.representative = genome_from(entry["representative_genome"], genome_config)
        elif entry["representative"] is not None:
            s.representative = population[entry["representative"]]
        species_set.species[s.key] = s
    species_set.genome_to_species = {g: s for g, s in data["genome_to_species"]}
    set_counter(species_set, "indexer", data["next_key"])


def random_state_to_data(state: tuple) -> list:
    version, internal, gauss_next = state
    return [version, list(internal), gauss_next]


def random_state_from_data(data: list) -> tuple:
    version, internal, gauss_next = data
    return (version, tuple(internal), gauss_next)
