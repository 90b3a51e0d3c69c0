"""A terrain or reference graph that would not fit in this process's memory is a clear ProblemError, before
anything large is allocated."""
import numpy as np
import pytest

from roverbench import problems
from roverbench.problems import memory
from roverbench.problems.reference.edge_costs import edge_model
from roverbench.problems.reference.graph import Graph


def test_a_map_over_the_limit_names_its_nodes_its_size_and_the_remedy(monkeypatch):
    monkeypatch.setattr(memory, "available", lambda: 2**30)
    # 5001 x 2501 nodes x 96 B = 1.12 GiB > 1 GiB; the default 201 x 101 nodes (1.9 MiB) fit
    with pytest.raises(problems.ProblemError, match=r"^a 5000 x 2500 m map at 1 m cells \(5,001 x 2,501 nodes\) "
                                                    r"needs about 1.12 GiB, more than the 1 GiB this process may "
                                                    r"use: use a coarser cell or a smaller map$"):
        problems.make("gaussian", n=6, cell=1.0)
    assert problems.make("gaussian", n=6).terrain.x.size == 201


def test_a_reference_graph_over_the_limit_says_to_turn_the_reference_off(monkeypatch):
    problem = problems.make("gaussian", n=6)
    graph = Graph(problem.terrain, edge_model(problem), problem.start, problem.goal)
    graph.grow(2)                      # at most 8 offsets x 20 301 nodes = 162 408 edges (fewer at the edges)
    assert 0.95 * 8 * 20301 < graph.n_edges <= 8 * 20301
    monkeypatch.setattr(memory, "available", lambda: 20 * 2**20)
    with pytest.raises(problems.ProblemError, match="set reference = false for this map"):
        graph.grow(3)                  # 8 more offsets: over 0.95 x 16 x 20 301 edges x 80 B = 23.5 MiB > 20 MiB


def test_the_limit_is_the_address_space_cap_when_lower_than_the_machine():
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = 8 * 2**30
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        assert memory.available() == min(cap, memory.os.sysconf("SC_PAGE_SIZE") * memory.os.sysconf("SC_PHYS_PAGES"))
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    assert np.isfinite(memory.available())
