"""The counted segments a planner gets: charged in the budget's unit, cached, refused once the budget is spent."""
import math

import pytest

from roverbench import problems
from roverbench.bench.cell.segments import CountedSegments

M = 200
SPACING = 5000.0 / (M - 1)


def flat():
    return problems.make("gaussian", n=3, m=M, relief=0.0)


def test_a_segment_costs_its_pieces_over_the_paths_samples():
    objective = CountedSegments(flat(), 10)
    objective.start()
    assert objective.charged == pytest.approx(1.0) and objective.nseg == 1       # the straight segment: M - 1 pieces
    assert [p.best for p in objective.trace] == [pytest.approx(500.0, rel=1e-12)]
    time, valid = objective.segment(0.0, 1250.0, 1000.0, 2000.0)
    assert valid and time == pytest.approx(1250.0 / 10.0, rel=1e-12)
    assert objective.charged == pytest.approx(1.0 + math.ceil(1250.0 / SPACING) / (M - 1))


def test_a_segment_read_again_is_free_and_a_state_check_costs_nothing():
    objective = CountedSegments(flat(), 10)
    first = objective.segment(0.0, 1250.0, 1000.0, 2000.0)
    charged = objective.charged
    assert objective.segment(0.0, 1250.0, 1000.0, 2000.0) == first and objective.charged == charged
    assert objective.nseg == 1
    assert objective.state_valid(10.0, 10.0) and not objective.state_valid(-1.0, 10.0)
    assert objective.nstate == 2 and objective.charged == charged


def test_the_budget_refuses_new_segments_once_spent():
    objective = CountedSegments(flat(), 2)
    objective.start()
    objective.segment(0.0, 1250.0, 5000.0, 0.0)        # 1.12 more: 2.12 of 2
    assert objective.spent and not objective.exhausted
    assert objective.segment(0.0, 0.0, 10.0, 0.0) == (math.inf, False) and objective.exhausted
    assert objective.nseg == 2 and objective.charged < 2 + math.hypot(5000, 2500) / 5000 + 1e-9
    assert objective.segment(0.0, 1250.0, 5000.0, 0.0)[1]      # known segments are still answered


def test_a_noted_best_enters_the_trace_only_when_it_improves():
    objective = CountedSegments(flat(), 10)
    objective.start()
    for cost in (600.0, 499.0, 499.5, math.inf, 498.0):
        objective.note_best(cost)
    assert [p.best for p in objective.trace] == [pytest.approx(500.0), 499.0, 498.0]
