"""Worker side of every executor: cache problems, warm up before any clock, run one cell into a result dict."""
import contextlib
import json
import math
import signal
import threading
import time

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS",
               "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
WARMUP_BUDGET = 30          # evaluations per solver in the warm-up solve


class WorkerState:
    """Per-process state: terrains built once (by recipe), warm-up done once, the calibration time."""

    def __init__(self):
        self._bases, self._problems = {}, {}
        self._warm = set()
        self.calibration = math.nan

    def problem(self, cell):
        """The cell's Problem: its terrain built from the recipe once per worker, re-posed once per N."""
        problem = self._problems.get((cell.recipe, cell.n))
        if problem is not None:
            return problem
        base = self._bases.get(cell.recipe)
        if base is None:
            from roverbench import problems

            source, params, m = cell.recipe
            base = self._bases[cell.recipe] = problems.make(source, n=cell.n, m=m, **json.loads(params))
        problem = base if base.n == cell.n else base.with_n(cell.n)
        if problem.key != cell.problem_key:
            raise RuntimeError(f"problem rebuilt in the worker has key {problem.key}, expected {cell.problem_key}")
        self._problems[(cell.recipe, cell.n)] = problem
        return problem

    def import_all(self):
        """Import the libraries and discover the plugins (done before the grid is known)."""
        import roverbench.bench.solve  # noqa: F401 - imports problems and solvers
        from roverbench import solvers

        solvers.available()

    def warm_up(self, cells, limit=None):
        """Compile and import what the cells use (one short solve per solver and gradient mode not yet
        warm, at most `limit` s in the main thread; failures are ignored, the cells themselves will show
        them), then time the calibration kernel once."""
        from roverbench.bench import calibration
        from roverbench.bench.solve import solve_one

        for cell in cells:
            if (cell.solver, cell.gradient) in self._warm:
                continue
            self._warm.add((cell.solver, cell.gradient))
            try:
                with _time_limit(limit):
                    solve_one(self.problem(cell), cell.solver, seed=0, budget=WARMUP_BUDGET, gradient=cell.gradient)
            except Exception:  # noqa: BLE001 - warm-up only; the real cell records any failure
                pass
        if math.isnan(self.calibration):
            self.calibration = calibration.measure()
        return self.calibration

    def run(self, cell):
        """Run one cell (or reference job); never raises: failures come back as status "error"."""
        started = time.time()
        try:
            from roverbench.bench import references
            from roverbench.bench.solve import solve_one

            if isinstance(cell, references.ReferenceJob):
                return references.compute(cell, self.problem)
            problem = self.problem(cell)
            out = solve_one(problem, cell.solver, seed=cell.seed, budget=cell.budget,
                            gradient=cell.gradient, record_iterates=cell.record_iterates)
            result = _from_outcome(out)
        except Exception as exc:  # noqa: BLE001 - a cell's failure is a result, the grid goes on
            result = failure("error", f"{type(exc).__name__}: {exc}")
        result["started_at"] = started
        result["calibration"] = self.calibration
        return result


def failure(status, message, wall_time=math.nan, **extra):
    """A result for a cell that produced no point (error, timeout, crashed worker)."""
    return {"status": status, "message": message, "plugin_success": None, "y": None, "evaluation": {},
            "nfev": None, "ngev": None, "nit": None, "wall_time": wall_time, "cpu_time": math.nan, "trace": [],
            "iterates": [], **extra}


def _from_outcome(out):
    return {"status": out.status, "message": out.message, "plugin_success": out.plugin_success, "y": out.y,
            "evaluation": out.evaluation, "nfev": out.nfev, "ngev": out.ngev, "nit": out.nit,
            "wall_time": out.wall_time, "cpu_time": out.cpu_time, "uses_reference": out.uses_reference,
            "ncev": out.ncev, "ncgev": out.ncgev, "constraint_mode": out.constraint_mode,
            "reference_time": out.reference_time, "trace": out.trace, "iterates": out.iterates or []}


class _WarmupTimeout(Exception):
    pass


@contextlib.contextmanager
def _time_limit(seconds):
    """Interrupt the block after `seconds` with SIGALRM (main thread only; no limit elsewhere)."""
    if seconds is None or threading.current_thread() is not threading.main_thread():
        yield
        return

    def expire(signum, frame):
        raise _WarmupTimeout()
    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


_STATE = None


def dask_task(cell, warmup_cells):
    """Entry point of a Dask task: one WorkerState per worker process, warmed up for a solver on the
    first task that uses it (tasks run in threads, so a hanging warm-up cannot be interrupted: it is
    confined to the cells of its own solver)."""
    global _STATE
    if _STATE is None:
        _STATE = WorkerState()
    _STATE.warm_up([w for w in warmup_cells if (w.solver, w.gradient) == (cell.solver, cell.gradient)])
    return _STATE.run(cell)
