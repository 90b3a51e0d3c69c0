"""A worker given its terrains by the client builds none: the scattered base is re-posed per N, key checked."""
import pytest

from roverbench import problems
from roverbench.bench.execution.worker import WorkerState
from roverbench.bench.grid.recipe import rebuild


def test_a_worker_adopting_a_scattered_terrain_builds_none(monkeypatch):
    recipe = ("gaussian", '{"seed": 4}', 500)
    base = rebuild(recipe, 5, {})
    state = WorkerState()
    state.take_terrains([(recipe, base)])

    def refuse(*args, **kwargs):
        raise AssertionError("the worker built a terrain it was given")
    monkeypatch.setattr(problems, "make", refuse)
    for n in (5, 8):
        cell = type("Cell", (), {"recipe": recipe, "n": n, "problem_key": rebuild(recipe, n, {recipe: base}).key})
        problem = state.problem(cell)
        assert problem.n == n and problem.key == cell.problem_key
        assert problem.mission_time(problem.straight_line()) == pytest.approx(problem.straight_time, rel=1e-12)


class _Client:
    """A stand-in for the Dask client: scatter() records what it sent and returns a future-like object."""

    def __init__(self):
        self.sent = []

    def scatter(self, data, hash, broadcast):
        self.sent.append((data.source, broadcast))
        return type("Future", (), {"status": "finished"})()


def test_the_client_builds_each_terrain_once_and_sends_it_to_every_worker():
    from roverbench.bench.execution.cluster import DaskExecutor

    executor = DaskExecutor(workers=2, timeout=10.0)
    executor._client = _Client()
    good, bad = ("gaussian", '{"seed": 4}', 500), ("gaussian", '{"seed": -1}', 500)
    job = lambda recipe, n: type("Job", (), {"recipe": recipe, "n": n})()     # noqa: E731 - a two-field record
    first = executor._scattered([job(good, 5), job(good, 8), job(bad, 5)])
    again = executor._scattered([job(good, 6)])
    assert [recipe for recipe, _ in first] == [good] and again == [(good, first[0][1])]
    assert executor._client.sent == [("gaussian", True)]                     # once, to every worker
    first[0][1].status = "lost"                                               # its workers are gone
    executor._scattered([job(good, 5)])
    assert len(executor._client.sent) == 2                                    # built and sent again


def test_a_cell_cancelled_for_a_terrain_lost_with_its_workers_goes_back_to_the_queue():
    from roverbench.bench.execution.cluster import DaskExecutor, _Task, _Worker

    executor = DaskExecutor(workers=2, timeout=10.0)
    recipe = ("gaussian", '{"seed": 4}', 500)
    job = type("Job", (), {"recipe": recipe, "n": 5})()
    future = type("Future", (), {"status": "cancelled", "key": "cell-x", "done": lambda self: True})()
    executor._terrains[recipe] = type("Future", (), {"status": "lost"})()
    executor._running[future] = _Task(job, _Worker("tcp://w", 1), 0.0, 0.0, False)
    assert list(executor._collect()) == [] and list(executor._pending) == [job] and not executor._running
