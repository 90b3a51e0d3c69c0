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
        self.sent.append(([problem.source for problem in data], broadcast))
        return [type("Future", (), {"status": "finished"})() for _ in data]


def test_the_client_builds_each_terrain_once_and_sends_it_to_every_worker():
    from roverbench.bench.execution.cluster import DaskExecutor

    executor = DaskExecutor(workers=2, timeout=10.0)
    executor._client = _Client()
    good, bad = ("gaussian", '{"seed": 4}', 500), ("gaussian", '{"seed": -1}', 500)
    job = lambda recipe, n: type("Job", (), {"recipe": recipe, "n": n})()     # noqa: E731 - a two-field record
    other = ("craters", '{"seed": 1}', 500)
    first = executor._scattered([job(good, 5), job(good, 8), job(bad, 5), job(other, 5)])
    again = executor._scattered([job(good, 6)])
    assert [recipe for recipe, _ in first] == [good, other] and again == [(good, first[0][1])]
    assert executor._client.sent == [(["gaussian", "craters"], True)]        # once, to every worker, in one call
    first[0][1].status = "lost"                                               # its workers are gone
    executor._scattered([job(good, 5), job(other, 5)])
    assert executor._client.sent[1:] == [(["gaussian"], True)]               # built and sent again, alone


def test_terrains_are_sent_in_batches_of_bounded_size(monkeypatch):
    """The client holds at most a batch of built terrains: past SCATTER_BATCH_BYTES a batch goes."""
    from roverbench.bench.execution import cluster

    monkeypatch.setattr(cluster, "SCATTER_BATCH_BYTES", 1)
    executor = cluster.DaskExecutor(workers=2, timeout=10.0)
    executor._client = _Client()
    recipes = [("gaussian", '{"seed": 4}', 500), ("craters", '{"seed": 1}', 500)]
    executor._scattered([type("Job", (), {"recipe": recipe, "n": 5})() for recipe in recipes])
    assert executor._client.sent == [(["gaussian"], True), (["craters"], True)]


def test_a_worker_is_handed_each_terrain_by_its_first_task_only():
    """A task that carries a scattered terrain makes the worker's tasks depend on it, which cost the scheduler
    ~3 ms a task: the worker keeps a terrain it took, so later tasks of it carry none; a new worker gets it again."""
    from collections import deque

    from roverbench.bench.execution.cluster import DaskExecutor, _Worker

    class Client(_Client):
        def submit(self, function, job, start, terrains, **options):
            self.tasks.append((options["workers"][0], job.key, [recipe for recipe, _ in terrains]))
            return object()

    executor = DaskExecutor(workers=2, timeout=10.0)
    executor._client = Client()
    executor._client.tasks = []
    recipe = ("gaussian", '{"seed": 4}', 500)
    cell = lambda key: type("Job", (), {"recipe": recipe, "n": 5, "key": key, "kind": "cell", "alone": False,  # noqa: E731
                                        "apart": False, "warm_up_as": ("sqp",)})()
    first, second = _Worker("tcp://a", 1, state="ready"), _Worker("tcp://b", 1, state="ready")
    executor._workers = {"tcp://a": first}
    executor._pending = deque([cell("1"), cell("2"), cell("3")])
    executor._submit()
    executor._running.clear()                       # its cell finished
    executor._workers["tcp://b"] = second
    executor._submit()
    assert executor._client.tasks == [("tcp://a", "1", [recipe]), ("tcp://a", "2", []), ("tcp://b", "3", [recipe])]
    assert len(executor._client.sent) == 1          # scattered once, before the first task


def test_a_cell_cancelled_for_a_terrain_lost_with_its_workers_goes_back_to_the_queue():
    from roverbench.bench.execution.cluster import DaskExecutor, _Task, _Worker

    executor = DaskExecutor(workers=2, timeout=10.0)
    recipe = ("gaussian", '{"seed": 4}', 500)
    job = type("Job", (), {"recipe": recipe, "n": 5})()
    future = type("Future", (), {"status": "cancelled", "key": "cell-x", "done": lambda self: True})()
    executor._terrains[recipe] = type("Future", (), {"status": "lost"})()
    executor._running[future] = _Task(job, _Worker("tcp://w", 1), 0.0, 0.0, False)
    assert list(executor._collect()) == [] and list(executor._pending) == [job] and not executor._running
