"""The background writer commits batches in order, all of them by close(), and stops at a failed write."""
import threading

import pytest

from roverbench.bench.results.store import Store
from roverbench.bench.results.writer import BackgroundWriter


class SlowStore:
    """Records the batches it is given; each write waits until the test releases it."""

    def __init__(self, fail_on=None):
        self.written, self.release, self.fail_on = [], threading.Event(), fail_on

    def write(self, runs, traces=(), iterates=()):
        self.release.wait(5)
        if runs[0]["key"] == self.fail_on:
            raise OSError("disk full")
        self.written.append([row["key"] for row in runs])


def test_batches_commit_in_order_off_the_calling_thread_and_all_by_close():
    store = SlowStore()
    writer = BackgroundWriter(store)
    for i in range(5):
        writer.submit([{"key": f"k{i}"}])          # returns while the store is still blocked
    writer.submit([])                               # an empty batch is no part
    assert store.written == []
    store.release.set()
    writer.close()
    assert store.written == [["k0"], ["k1"], ["k2"], ["k3"], ["k4"]]


def test_a_failed_write_is_raised_once_and_no_later_batch_is_committed():
    store = SlowStore(fail_on="k1")
    store.release.set()
    writer = BackgroundWriter(store)
    for i in range(4):
        writer.submit([{"key": f"k{i}"}])
    with pytest.raises(OSError, match="disk full"):
        writer.close()
    assert store.written == [["k0"]]


def test_rows_written_through_it_read_back_from_the_store(tmp_path):
    store = Store(tmp_path / "store").open()
    try:
        writer = BackgroundWriter(store)
        writer.submit([{"key": "a", "n": 3, "status": "converged"}], [{"key": "a", "nfev": 1}])
        writer.submit([{"key": "b", "n": 4, "status": "budget"}])
        writer.close()
        runs = store.read("runs", columns=["key", "n", "status"]).to_pylist()
        assert runs == [{"key": "a", "n": 3, "status": "converged"}, {"key": "b", "n": 4, "status": "budget"}]
        assert store.read("traces", columns=["key", "nfev"]).to_pylist() == [{"key": "a", "nfev": 1}]
    finally:
        store.close()
