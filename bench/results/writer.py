"""Commit a run's batches of rows on a background thread, in order, so the dispatch loop never waits on parquet.

The store is not thread-safe: while a writer is open, only its thread touches the store; close() returns
once every submitted batch is committed (or re-raises the first write error), and only then may the run
read the store again.
"""
import queue
import threading


class BackgroundWriter:
    """submit() queues a batch (runs, traces, iterates row lists) for store.write; close() drains and stops."""

    def __init__(self, store):
        _prime_pyarrow()
        self._store = store
        self._queue = queue.Queue()
        self._error, self._reported = None, False
        self._thread = threading.Thread(target=self._loop, name="roverbench-writer", daemon=True)
        self._thread.start()

    def submit(self, runs, traces=(), iterates=()):
        """Queue one batch (the lists are the writer's from now on); raises a previous batch's write error."""
        self._raise()
        if runs:
            self._queue.put((runs, traces, iterates))

    def close(self):
        """Commit every queued batch, stop the thread, and raise the first write error if there was one."""
        self._queue.put(None)
        interrupted = None
        while self._thread.is_alive():      # a Ctrl-C here must not hand the store to the caller mid-write
            try:
                self._thread.join()
            except KeyboardInterrupt as exc:
                interrupted = exc
        if interrupted is not None:
            raise interrupted
        self._raise()

    def _loop(self):
        while (batch := self._queue.get()) is not None:
            if self._error is None:         # after a failed write, later batches are dropped, not reordered
                try:
                    self._store.write(*batch)
                except BaseException as exc:  # re-raised in the run's thread by submit/close
                    self._error = exc

    def _raise(self):
        """Raise the write error once (later batches stay dropped: rows are never committed out of order)."""
        if self._error is not None and not self._reported:
            self._reported = True
            raise self._error


def _prime_pyarrow():
    """Convert one Python list with pyarrow now: its first conversion imports pandas (0.35 s of CPU), better
    spent while the client waits for its workers than by this thread while they run."""
    import pyarrow as pa

    pa.array([0.0])
