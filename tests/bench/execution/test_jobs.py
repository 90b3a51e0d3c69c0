"""The executor protocol: every job kind declares what executors need; the next job; the retry policy."""
from collections import deque

from roverbench.bench.cell.result import CellResult, GradCostResult, ReferenceResult
from roverbench.bench.execution.calibration import GradCostJob
from roverbench.bench.execution.jobs import Retries, lost, take
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.references import ReferenceJob

CONFIG = 'n = [3]\nsolvers = ["sqp"]\nreference = false\n[[problems]]\nsource = "gaussian"\n'


def a_cell():
    return grid_lib.expand(config_lib.parse(CONFIG)).cells[0]


def test_each_job_kind_declares_its_kind_result_type_and_warm_up():
    cell = a_cell()
    reference = ReferenceJob(key="r", recipe=cell.recipe, n=3, problem_key=cell.problem_key, variants=())
    grad_cost = GradCostJob.of(cell)
    assert [(j.kind, j.alone, j.apart, j.result_type, j.warm_up_as) for j in (cell, reference, grad_cost)] == [
        ("cell", False, False, CellResult, ("sqp", "exact", "seed", "waypoints")),
        ("reference", False, True, ReferenceResult, None),
        ("grad-cost", True, True, GradCostResult, None)]


def test_a_lost_job_gets_a_result_of_its_own_type():
    cell = a_cell()
    timeout = lost(cell, "timeout", "exceeded", wall_time=2.0)
    assert isinstance(timeout, CellResult) and (timeout.status, timeout.wall_time, timeout.nfev) == ("timeout", 2.0,
                                                                                                     None)
    assert isinstance(lost(GradCostJob.of(cell), "error", "died"), GradCostResult)


def test_a_job_marked_alone_waits_until_no_other_job_runs():
    cell = a_cell()
    alone = GradCostJob.of(cell)
    pending = deque([alone])
    assert take(pending, [cell]) is None and list(pending) == [alone]
    assert take(pending, []) is alone and not pending
    pending = deque([cell, alone])
    assert take(pending, [cell]) is cell and list(pending) == [alone]


def test_no_cell_starts_beside_a_reference_nor_a_reference_beside_a_cell():
    cell = a_cell()
    reference = ReferenceJob(key="r", recipe=cell.recipe, n=3, problem_key=cell.problem_key, variants=())
    pending = deque([cell])
    assert take(pending, [reference]) is None and list(pending) == [cell]
    assert take(pending, [cell]) is cell
    pending = deque([reference, cell])
    assert take(pending, [cell]) is None
    assert take(pending, [reference]) is reference and take(pending, [reference]) is None
    assert take(pending, []) is cell


def test_a_lost_job_runs_once_more_then_fails():
    retries, cell = Retries(), a_cell()
    assert retries.again(cell) and not retries.again(cell) and not retries.again(cell)
    assert Retries().again(cell)
