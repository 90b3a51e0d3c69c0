"""Worker side of every executor: cache problems, warm up before any clock, run one job into its typed result.

A result whose failure is the environment's rather than the solver's (the solver unknown here, an import
that fails, a problem rebuilt with another key) has `environment` set: the run does not store it. A cell
that ran out of its memory limit has `replace_worker` set: its worker is replaced after it."""
import contextlib
import importlib
import math
import os
import signal
import sys
import threading
import time
import traceback

from roverbench.bench.cell.result import CellResult, GradCostResult
from roverbench.bench.execution import memory
from roverbench.bench.execution.jobs import lost
from roverbench.bench.grid.recipe import rebuild

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS",
               "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
WARMUP_BUDGET = 30          # evaluations per solver in the warm-up solve
ENVIRONMENT_ERRORS = (ImportError,)     # what a plugin raises when the machine fails it (ModuleNotFoundError too)
CALIBRATION_LIMIT = 30.0    # s for the preload's calibration child
START_TOPIC = "roverbench-cell-start"   # Dask event: a cell task finished its warm-up and starts the cell
RUNNERS = {"cell": "_run_cell", "reference": "_run_reference", "grad-cost": "_run_grad_cost"}   # by job kind


def straight_line(problem, formulation):
    """(time, feasible) of the problem's straight line in the formulation (a success test anchors on it only when
    it is feasible)."""
    if formulation == "free":
        from roverbench.problems import free

        evaluation = free.evaluate(problem, free.straight_path(problem))
        return evaluation["mission_time"], bool(evaluation["feasible"])
    return problem.straight_time, bool(problem.feasible(problem.straight_line()))


class EnvironmentFailure(Exception):
    """The worker cannot run the cell as the client defined it: not the solver's failure."""


class WorkerState:
    """Per-process state: terrains built once (by recipe), warm-up done once, the calibration time, and the
    memory limit of a solve (bytes; None: no limit)."""

    def __init__(self):
        self._bases, self._problems = {}, {}
        self._warm = set()
        self.calibration = math.nan
        self.memory = None

    def problem(self, cell):
        """The cell's Problem: its terrain built from the recipe once per worker, re-posed once per N."""
        problem = self._problems.get((cell.recipe, cell.n))
        if problem is not None:
            return problem
        problem = rebuild(cell.recipe, cell.n, self._bases)
        if problem.key != cell.problem_key:
            raise EnvironmentFailure(f"problem rebuilt in the worker has key {problem.key}, expected "
                                     f"{cell.problem_key}")
        self._problems[(cell.recipe, cell.n)] = problem
        return problem

    def take_terrains(self, terrains):
        """Take (recipe, built base Problem) pairs the client scattered, so that this worker builds none of them."""
        for recipe, base in terrains:
            self._bases.setdefault(recipe, base)

    def import_all(self):
        """Import the libraries and discover the plugins (done before the grid is known)."""
        import roverbench.bench.cell.solve  # noqa: F401 - imports problems and solvers
        from roverbench import solvers

        solvers.available()

    def adopt(self, path, environ):
        """Take the client's sys.path and environment variables (a local worker is forked from a process
        started before them: plugins installed since, a cache directory set since), and discover the plugins
        again. Libraries imported earlier keep what they read then (thread counts are 1 everywhere)."""
        sys.path[:] = path
        os.environ.clear()
        os.environ.update(environ)
        importlib.invalidate_caches()
        from roverbench import solvers

        solvers.refresh()

    def prepare(self, cells):
        """Build the cells' problems and call each of their kernels once (value, value and gradient, and with
        constraints their values and Jacobian: compiled, or loaded from numba's cache, before any clock), then
        time the calibration kernel once."""
        from roverbench.bench.execution import calibration

        for cell in cells:
            problem = self.problem(cell)
            y = problem.straight_line()
            problem.value_and_grad(y)
            problem.mission_time(y)
            if problem.n_constraints:
                problem.constraints(y)
                problem.constraints_jac(y)
        if math.isnan(self.calibration):
            self.calibration = calibration.measure()
        return self.calibration

    def warm_up(self, cells, limit=None):
        """Compile and import what the cells use: every kernel of their problems (prepare), and one short solve
        per (solver, gradient mode, kernels) not yet warm, at most `limit` s each in the main thread, under the
        memory limit (failures are ignored, the cells themselves will show them); then time the calibration
        kernel once."""
        from roverbench.bench.cell.solve import solve_one

        self.prepare(cells)
        for cell in cells:
            if cell.warm_up_as in self._warm:
                continue
            self._warm.add(cell.warm_up_as)
            try:
                with _time_limit(limit), memory.limit(self.memory):
                    solve_one(self.problem(cell), cell.solver, seed=0, budget=WARMUP_BUDGET, gradient=cell.gradient,
                              formulation=cell.formulation)
            except Exception:  # warm-up only; the real cell records any failure
                pass
        self.prepare([])

    def run(self, job):
        """Run one job (a cell, a reference, the grad-cost measurement) by its kind; never raises: failures
        come back as its result type with status "error"."""
        started = time.time()
        try:
            result = getattr(self, RUNNERS[job.kind])(job)
        except EnvironmentFailure as exc:
            result = lost(job, "error", str(exc), environment=True)
        except Exception as exc:  # a job's failure is a result, the grid goes on
            result = lost(job, "error", f"{type(exc).__name__}: {exc}")
            if isinstance(result, CellResult):
                result.traceback = traceback.format_exc()
        result.started_at, result.calibration = started, self.calibration
        return result

    def _run_reference(self, job):
        from roverbench.bench import references

        return references.compute(job, self.problem)

    def _run_grad_cost(self, job):
        from roverbench.bench.execution import calibration

        start = time.perf_counter()
        value = calibration.grad_cost(self.problem(job))
        return GradCostResult("ok", grad_cost=value, wall_time=time.perf_counter() - start)

    def _run_cell(self, cell):
        """A cell's result, with its problem's straight-line time once the problem is built (the client does
        not compute it) and the plugin's exception class read here and cleared (the client need not import
        the plugin to unpickle the result)."""
        from roverbench import solvers
        from roverbench.bench.cell.solve import solve_one

        try:
            plugin, _ = solvers.resolve(cell.solver)
        except solvers.SolverError as exc:
            raise EnvironmentFailure(f"solver {cell.solver!r} cannot be resolved in the worker: {exc}") from None
        if str(plugin.version) != cell.solver_version:
            raise EnvironmentFailure(f"solver {cell.solver!r} is version {plugin.version} in the worker, "
                                     f"{cell.solver_version} in the client")
        problem = self.problem(cell)
        with memory.limit(self.memory):
            try:
                result = solve_one(problem, cell.solver, seed=cell.seed, budget=cell.budget, gradient=cell.gradient,
                                   record_iterates=cell.record_iterates, formulation=cell.formulation)
            except MemoryError as exc:
                result = CellResult("error", f"MemoryError: {exc}", raised=MemoryError)
        raised, result.raised = result.raised, None
        result.straight_time, result.straight_feasible = straight_line(problem, cell.formulation)
        if result.status != "error" or raised is None:
            return result
        if self.memory is not None and issubclass(raised, MemoryError):
            result.message = (f"memory limit: the cell exceeded its {memory.describe(self.memory)} memory "
                              f"limit ({result.message})")
            result.replace_worker = True
        elif issubclass(raised, ENVIRONMENT_ERRORS):
            result.environment = True
        return result


_PRELOADED = None       # the WorkerState that preload() warmed in the process local workers are forked from


def preload(limit):
    """Warm a WorkerState in this process before it forks the local workers (bench/execution/preload.py): the seed
    model's kernels loaded, the calibration kernel timed by a child on another core meanwhile, every module the
    source hash covers imported (so no worker loads one from disk later; the built-in plugins' too) and the
    fingerprint's snapshot taken, in at most `limit` s. A failure or an overrun here is left to the workers,
    which then do it themselves."""
    global _PRELOADED
    try:
        with _time_limit(limit):
            from roverbench import problems
            from roverbench.bench.execution import fingerprint

            problem = problems.make("gaussian", n=3, seed=0)
            problem.value_and_grad(problem.straight_line())     # numba initialized: the child's load is quick
            calibration = _calibrate_in_child()
            state = WorkerState()
            try:
                for name in fingerprint.hashed_modules():      # the built-in plugins' modules among them
                    if name != "roverbench.bench.execution.preload":
                        importlib.import_module(name)
                fingerprint.source_hash()
            finally:
                state.calibration = calibration()          # the child reaped and its pipe closed, whatever happened
            state.prepare([])                              # times the kernel here if the child gave nothing
        _PRELOADED = state
    except BaseException:  # only a head start (a Ctrl-C here too): the workers redo it
        _PRELOADED = None


def _calibrate_in_child():
    """Fork a child that times the calibration kernel (its least CPU time: another process beside it does not
    change it) while this process goes on importing; returns a function that waits for the value (NaN if the
    child gave none)."""
    from roverbench.bench.execution import calibration

    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:                    # the child: measure, write, and leave without running anything else
        try:
            os.close(read)
            signal.setitimer(signal.ITIMER_REAL, CALIBRATION_LIMIT)    # a hang ends the child (no value)
            os.write(write, repr(calibration.measure()).encode())
        finally:
            os._exit(0)
    os.close(write)

    def value():
        with os.fdopen(read, "rb") as pipe:
            data = pipe.read()
        os.waitpid(pid, 0)
        try:
            return float(data)
        except ValueError:
            return math.nan
    return value


def worker_state():
    """A local worker's state: the preloaded one it was forked with, else a new one."""
    return _PRELOADED if _PRELOADED is not None else WorkerState()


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


def _dask_state():
    global _STATE
    if _STATE is None:
        _STATE = WorkerState()
    return _STATE


def dask_check(expected, cells, memory_limit, terrains=()):
    """First task on a Dask worker: its fingerprint and nanny; when the fingerprint is the client's, also the
    cells' problems made from the scattered `terrains` ((recipe, base) pairs) and the calibration timed (the
    client compares, so old code here cannot lie)."""
    from distributed import get_worker

    from roverbench.bench.execution import fingerprint

    state = _dask_state()
    state.import_all()
    actual = fingerprint.compute()
    if actual == expected:
        state.memory = memory.resolve(memory_limit)
        state.take_terrains(terrains)
        state.prepare(cells)
    return {"fingerprint": actual, "nanny": get_worker().nanny}


def dask_cell(cell, warmup, terrains=()):
    """A cell task: adopt its scattered terrain ((recipe, base) pairs), warm up its solver (the first time this
    worker sees it, unless warmup is None), tell the client the cell starts (its deadline runs from there), then
    run it. Tasks run in threads, so a hanging warm-up cannot be interrupted here: the client replaces the worker."""
    from distributed import get_worker

    state = _dask_state()
    state.take_terrains(terrains)
    if warmup is not None:
        state.warm_up([warmup])
    worker = get_worker()
    worker.log_event(START_TOPIC, worker.get_current_task())
    return state.run(cell)
