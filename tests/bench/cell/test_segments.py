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


def test_a_segment_that_would_pass_the_budget_is_refused_and_ends_the_run():
    objective = CountedSegments(flat(), 2)              # 2 x 199 = 398 pieces
    objective.start()                                   # 199 pieces
    objective.segment(0.0, 0.0, 2500.0, 0.0)            # 2500 m / 25.13 m = 99.5: 100 pieces, 299 in all
    assert objective.charged == 299 / 199 and not objective.spent
    assert objective.segment(0.0, 100.0, 2500.0, 100.0) == (math.inf, False)      # 100 more: 399 > 398
    assert objective.exhausted and objective.spent and objective.charged == 299 / 199 and objective.nseg == 2
    assert objective.segment(0.0, 0.0, 10.0, 0.0) == (math.inf, False)            # 1 piece would fit: spent
    assert objective.segment(0.0, 0.0, 2500.0, 0.0)[1]          # known segments are still answered


def test_a_segment_that_fills_the_budget_exactly_is_read():
    objective = CountedSegments(flat(), 2)
    objective.start()
    assert objective.segment(0.0, 0.0, 5000.0, 0.0)[1]          # 199 pieces: 398 of 398
    assert objective.charged == 2 and objective.spent and not objective.exhausted
    assert objective.segment(0.0, 0.0, 10.0, 0.0) == (math.inf, False) and objective.exhausted


def test_a_known_segment_is_looked_up_free_and_an_unread_one_is_none():
    objective = CountedSegments(flat(), 10)
    assert objective.known(0.0, 1250.0, 1000.0, 2000.0) is None
    read = objective.segment(0.0, 1250.0, 1000.0, 2000.0)
    charged = objective.charged
    assert objective.known(0.0, 1250.0, 1000.0, 2000.0) == read and objective.charged == charged
    assert objective.known(1000.0, 2000.0, 0.0, 1250.0) is None        # the other direction was not read


def test_a_noted_best_enters_the_trace_only_when_it_improves():
    objective = CountedSegments(flat(), 10)
    objective.start()
    for cost in (600.0, 499.0, 499.5, math.inf, 498.0):
        objective.note_best(cost)
    assert [p.best for p in objective.trace] == [pytest.approx(500.0), 499.0, 498.0]
