"""Run a grid: validate the config, open the store, run the missing cells, write rows in batches, annotate.

Nothing touches the store before the config, every problem and every solver have been validated.
"""
import math
import statistics
import sys
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from roverbench.bench import references
from roverbench.bench.execution import calibration, fingerprint
from roverbench.bench.execution.worker import straight_line
from roverbench.bench.grid import config as config_lib
from roverbench.bench.grid import expand as grid_lib
from roverbench.bench.progress import Progress, summary_table
from roverbench.bench.results import annotation_note
from roverbench.bench.results import meta as meta_lib
from roverbench.bench.results.contract import SCHEMA_VERSION
from roverbench.bench.results.store import Store, closed_intact
from roverbench.bench.results.writer import BackgroundWriter

EXECUTORS = ("local", "dask")
FLUSH_SECONDS = 2.0     # a batch of rows is committed at least this often ...
FLUSH_ROWS = 100        # ... or when it has this many rows


class RunError(ValueError):
    """Bad run options (executor, workers, scheduler, connect timeout)."""


@dataclass
class RunReport:
    """What a run did: cell counts, timings and the harness overhead."""
    store: Path
    cells: int
    ran: int
    wall_time: float
    job_time: float
    slots: int
    references: int = 0
    reference_time: float = 0.0
    not_stored: tuple = ()      # (cell, message) of the cells the environment failed: no row, retried next run
    grad_cost: float | None = None  # measured by the run's last job (calibration.GradCostJob); None if none ran

    @property
    def overhead(self):
        """slots x wall time / sum of the jobs' own times (cell solves and references); 1.0 is perfect."""
        return self.slots * self.wall_time / self.job_time if self.job_time > 0 else math.nan


def run(config_path, out=None, workers=None, executor="local", scheduler=None, force=False, keep_errors=False,
        retry_timeouts=False, connect_timeout=10.0, stream=None, out_stream=None, started=None, keep_stale=False,
        cluster=None):
    """Run the config's grid into the store at `out` (default results/<name>); returns a RunReport.
    `cluster`: a cluster recipe's path (bench/execution/recipes.py), whose workers run the grid on Dask.

    A rerun runs the missing cells and retries the `error` rows (not with keep_errors) and the `timeout` rows
    (with retry_timeouts), and the cells a plugin's changed source made stale (not with keep_stale); force
    reruns every cell. The wall time runs from here to the last committed row:
    it includes validation, worker start-up and warm-up. Local workers start warming as planning begins (their
    imports overlap it: 1.5-2 s of a small grid's 7 s), unless the store was closed intact, where a rerun most
    often has nothing to do (warming workers for nothing doubled its time on 2 cores): then with the first job.
    `started` (time.monotonic()) moves its start earlier,
    to the command's own (the CLI passes it, so the imports before this call count too)."""
    start = time.monotonic() if started is None else started
    stream, out_stream = stream or sys.stderr, out_stream or sys.stdout
    config = config_lib.load(config_path)
    recipe = _recipe(cluster, workers, executor, scheduler)
    workers = recipe.workers if recipe else config.workers if workers is None else workers
    _check_options(workers, executor, scheduler, connect_timeout)
    pool = _executor(executor, workers, config, scheduler, connect_timeout, recipe)
    root = Path(out) if out else Path("results") / config.name
    if executor == "dask" or force or not closed_intact(root):
        pool.start()        # a scheduler reached (or not) before the store is touched; local workers warm meanwhile
    try:
        grid = grid_lib.expand(config)
        environment = fingerprint.Environment(fingerprint.compute(), plugins=_plugin_names(grid))
        store = Store(root).open()
        try:
            todo = _cells_to_run(store, grid, force, keep_errors, retry_timeouts, keep_stale, stream)
            known, ref_jobs = references.plan(grid) if config.reference else (references.Known(), [])
            meta = _start_meta(store, config, config_path, executor, scheduler or cluster, workers, len(grid.cells),
                               len(todo))
            store.write_meta(meta)
            report, calibrations = _execute(store, grid, config, todo, ref_jobs, known, pool, environment, stream,
                                            start)
            if not annotation_note.current(store, known.t_ref, known.seeded, known.t_ref_lower):
                from roverbench.bench.results.annotate import annotate  # pandas: only when there is work

                annotate(store, known.t_ref, known.seeded, known.t_ref_lower)
            store.compact()             # one part per table: reads stay cheap however many batches a run took
            summary_columns = ["key", "solver", "status", "improvement", "improvement_pct", "wall_time"]
            rows = store.read("runs", columns=summary_columns)
            print(summary_table(rows, only={c.key for c in grid.cells}), file=out_stream)
            print(_overhead_line(report), file=out_stream)
            if report.not_stored:
                print(_not_stored_line(report.not_stored), file=stream)
            if report.grad_cost is not None:
                meta["grad_cost"] = report.grad_cost
            meta.update(finished_at=_now(), wall_time=report.wall_time, job_time=report.job_time,
                        overhead=report.overhead, slots=report.slots, parent_cpu_time=time.process_time(),
                        references=report.references, reference_time=report.reference_time,
                        calibration=statistics.median(calibrations) if calibrations else None,
                        not_stored=len(report.not_stored))
            store.write_meta(meta)
            return report
        finally:
            store.close()
    finally:
        pool.close()


def _recipe(cluster, workers, executor, scheduler):
    """The cluster recipe at `cluster` (its worker count replaced by `workers` when given), or None."""
    if cluster is None:
        return None
    if executor != "dask" or scheduler is not None:
        raise RunError("--cluster needs --executor dask and no --scheduler (the recipe starts the scheduler)")
    from roverbench.bench.execution import recipes

    return recipes.load(cluster, workers)


def _check_options(workers, executor, scheduler, connect_timeout):
    if executor not in EXECUTORS:
        raise RunError(f"--executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise RunError(f"--workers must be an integer >= 1, got {workers!r}")
    if scheduler is not None and executor != "dask":
        raise RunError("--scheduler needs --executor dask")
    if isinstance(connect_timeout, bool) or not isinstance(connect_timeout, (int, float)) or not connect_timeout > 0:
        raise RunError(f"--connect-timeout must be a positive number of seconds, got {connect_timeout!r}")


def _plugin_names(grid):
    """The grid's plugin names, in grid order (a worker's difference names them first)."""
    from roverbench import solvers

    labels = dict.fromkeys(c.solver for c in grid.cells)
    return tuple(dict.fromkeys(solvers.resolve(label)[0].name for label in labels))


def _cells_to_run(store, grid, force, keep_errors, retry_timeouts, keep_stale=False, stream=None):
    """Cells missing from the store (all with force; also those lacking requested iterates), those whose
    stored status is `error` (unless keep_errors) or `timeout` (with retry_timeouts), and those a plugin whose
    source changed without a version bump ran (unless keep_stale; one line says so either way); the stored
    rows of cells that run again are superseded as their new rows commit, so every cell keeps one row."""
    stored = store.read("runs", columns=["key", "status", "solver_source"])
    keys, statuses = stored.column("key").to_pylist(), stored.column("status").to_pylist()
    done = set(keys)
    retry = {status for status, wanted in (("error", not keep_errors), ("timeout", retry_timeouts)) if wanted}
    again = {key for key, status in zip(keys, statuses) if status in retry}
    stale = _stale(dict(zip(keys, stored.column("solver_source").to_pylist())), grid, keep_stale,
                   stream or sys.stderr)
    again |= set() if keep_stale else stale
    with_iterates = store.keys("iterates")
    todo = [c for c in grid.cells if force or c.key not in done or c.key in again
            or (c.record_iterates and c.key not in with_iterates)]
    store.supersede({c.key for c in todo} & done)
    return todo


def _stale(source, grid, keep_stale, stream):
    """Keys of stored cells (`source`: key -> the plugin module source hash its row records) whose plugin module
    source differs from the one this run would use (the version unchanged: the key is the same), with one line
    per plugin; rows stored before sources were recorded are kept, with one warning."""
    stale, unknown = {}, 0
    for cell in grid.cells:
        if cell.key not in source:
            continue
        if source[cell.key] is None:
            unknown += 1
        elif cell.solver_source and source[cell.key] != cell.solver_source:
            stale.setdefault(cell.solver_name.split("[")[0], []).append(cell.key)
    then = "kept (--keep-stale)" if keep_stale else "running them again (--keep-stale keeps them)"
    for plugin, keys in sorted(stale.items()):
        print(f"roverbench: {len(keys)} stored cells of {plugin} ran another source of its module under the same "
              f"version: {then}", file=stream)
    if unknown:
        print(f"roverbench: warning: {unknown} stored cells predate source hashes: kept (--force reruns them)",
              file=stream)
    return {key for keys in stale.values() for key in keys}


def _warmup(cells):
    """One cell per (solver, gradient, kernels), the smallest N: what a worker runs once before any cell."""
    chosen = {}
    for cell in cells:
        best = chosen.get(cell.warm_up_as)
        if best is None or cell.n < best.n:
            chosen[cell.warm_up_as] = cell
    return list(chosen.values())


def _executor(name, workers, config, scheduler, connect_timeout, recipe):
    if name == "dask":
        from roverbench.bench.execution.cluster import DaskExecutor
        return DaskExecutor(workers, config.timeout, scheduler=scheduler, connect_timeout=connect_timeout,
                            memory=config.memory, recipe=recipe)
    from roverbench.bench.execution.local import LocalExecutor
    return LocalExecutor(workers, config.timeout, memory=config.memory)


def _execute(store, grid, config, todo, ref_jobs, known, executor, environment, stream, start):
    """Run the reference jobs, then the cells (each longest first; no cell runs beside a reference, whose
    memory traffic slowed sa cells 1.4-1.6x), then the gradient-cost job, committing rows every FLUSH_SECONDS /
    FLUSH_ROWS on a background thread (every batch committed before this returns)."""
    jobs = sorted([*ref_jobs, *todo], key=lambda j: (not j.apart, -j.cost))
    jobs += [calibration.GradCostJob.of(grid.cells[0])] if jobs else []
    if not jobs:
        return RunReport(store=store.root, cells=len(grid.cells), ran=0, wall_time=time.monotonic() - start,
                         job_time=0.0, slots=executor.slots), []
    progress = Progress(todo, skipped=len(grid.cells) - len(todo), references=ref_jobs, stream=stream,
                        slots=executor.slots, workers=getattr(executor, "workers_state", None))
    collected = _Collected(grid, config, known, progress, stream)
    writer, last_flush = BackgroundWriter(store), time.monotonic()
    try:
        for event in executor.run(jobs, _warmup(todo), environment):
            if event is not None:
                job, result = event
                getattr(collected, HANDLERS[job.kind])(job, result)
            if collected.rows >= FLUSH_ROWS or (collected.rows and time.monotonic() - last_flush >= FLUSH_SECONDS):
                writer.submit(*collected.take_batch())
                last_flush = time.monotonic()
            collected.progress.draw()
    finally:
        try:
            writer.submit(*collected.take_batch(wait=True))
        finally:
            writer.close()
    wall = time.monotonic() - start
    collected.progress.finish()
    return RunReport(store=store.root, cells=len(grid.cells), ran=len(todo), wall_time=wall,
                     job_time=collected.job_time, slots=executor.slots, references=len(ref_jobs),
                     reference_time=collected.reference_time, not_stored=tuple(collected.not_stored),
                     grad_cost=collected.grad_cost), [c for c in collected.calibrations if math.isfinite(c)]


HANDLERS = {"cell": "on_cell", "reference": "on_reference", "grad-cost": "on_grad_cost"}   # by job kind


class _Collected:
    """What the finished jobs of a run add up to: the batch of rows not yet committed, the job times, the
    calibrations, the cells not stored, the references and the gradient cost; one handler per job kind."""

    def __init__(self, grid, config, known, progress, stream):
        self.grid, self.config, self.known, self.progress, self.stream = grid, config, known, progress, stream
        self.batch, self.calibrations, self.not_stored = ([], [], []), [], []
        self.job_time = self.reference_time = 0.0
        self.grad_cost = None
        self.straight = {}              # (problem key, formulation) -> (straight-line time, feasible), as the workers
                                        # report them
        self.held = []                  # (cell, result) waiting for their problem's straight line
        self.computing = {}             # (problem key, formulation) -> the thread computing it on the client

    @property
    def rows(self):
        return len(self.batch[0])

    def take_batch(self, wait=False):
        """The rows to commit; `wait`: the held rows too, once the client has their straight lines."""
        for thread in self.computing.values() if wait else ():
            thread.join()
        self._release()
        batch, self.batch = self.batch, ([], [], [])
        return batch

    def on_cell(self, cell, result):
        """A cell's rows; none when the environment failed it. A row whose worker never built its problem (a
        timeout, a dead worker) takes the straight line's time and feasibility from a sibling cell or from the
        client's problem, computed on a thread (its first use loads the kernels: the executor's loop, which
        enforces the other cells' deadlines, must not wait for that); the row is held until then."""
        self.job_time += _seconds(result.wall_time)
        if result.environment:
            self.not_stored.append((cell, " ".join(str(result.message).split())))
            self.progress.update(cell, "error", result.wall_time)
            return
        if result.straight_time is not None:
            self.straight[cell.problem_key, cell.formulation] = (result.straight_time, result.straight_feasible)
        self.held.append((cell, result))
        self.calibrations.append(result.calibration)
        self.progress.update(cell, result.status, result.wall_time)
        self._release()

    def _release(self):
        """Move the held rows whose straight line is known into the batch; start computing the others'."""
        held, self.held = self.held, []
        for cell, result in held:
            if (cell.problem_key, cell.formulation) not in self.straight:
                self.held.append((cell, result))
                self._compute_straight(cell.problem_key, cell.formulation)
                continue
            if result.straight_time is None:
                known = self.straight[cell.problem_key, cell.formulation]
                if isinstance(known, Exception):
                    raise known
                result.straight_time, result.straight_feasible = known
            self.batch[0].append(result.to_row(cell, self.config.hash))
            self.batch[1].extend(result.trace_rows(cell))
            self.batch[2].extend(result.iterate_rows(cell))

    def _compute_straight(self, problem_key, formulation):
        if (problem_key, formulation) in self.computing:
            return

        def compute():
            problem = self.grid.problems[problem_key]
            try:
                self.straight[problem_key, formulation] = straight_line(problem, formulation)
            except Exception as exc:        # raised in the run's own thread, by _release
                self.straight[problem_key, formulation] = exc
        thread = self.computing[problem_key, formulation] = threading.Thread(target=compute, daemon=True,
                                                                name="roverbench-straight-line")
        thread.start()

    def on_reference(self, job, result):
        self.job_time += _seconds(result.wall_time)
        self.reference_time += _seconds(result.wall_time)
        if not references.absorb(job, result, self.known):
            print(f"roverbench: warning: reference {job.key} failed ({result.status}: {result.message}); its "
                  f"t_ref and gap stay NaN", file=self.stream)
        self.progress.update(job, seconds=result.wall_time)

    def on_grad_cost(self, job, result):
        """The gradient-cost job's value, or None with a warning (the store keeps its previous grad_cost)."""
        if result.status == "ok" and math.isfinite(result.grad_cost):
            self.grad_cost = result.grad_cost
            return
        print(f"roverbench: warning: the gradient cost was not measured ({result.status}: {result.message}); "
              f"meta.json keeps the previous grad_cost, if any", file=self.stream)


def _seconds(value):
    return value if value is not None and math.isfinite(value) else 0.0


def _overhead_line(report):
    if report.ran == 0 and not report.references:
        return f"all {report.cells} cells were already in {report.store}; nothing ran"
    refs = (f" and {report.references} references ({report.reference_time:.1f} s of the job time)"
            if report.references else "")
    return (f"ran {report.ran} of {report.cells} cells{refs} in {report.wall_time:.1f} s on {report.slots} workers; "
            f"harness overhead = workers x wall / sum of job times = {report.slots} x {report.wall_time:.1f} s / "
            f"{report.job_time:.1f} s = {report.overhead:.3f}")


def _not_stored_line(not_stored):
    cell, message = not_stored[0]
    return (f"roverbench: warning: {len(not_stored)} cells not stored: the environment failed them, not the "
            f"solver (first: {cell.solver_name} n={cell.n} seed={cell.seed}: {message}); rerunning retries them")


def _start_meta(store, config, config_path, executor, scheduler, workers, cells, todo):
    previous = store.read_meta()
    history = previous.pop("history", [])
    if previous:
        history.append(previous)
    kept = {"grad_cost": previous["grad_cost"]} if "grad_cost" in previous else {}   # until this run measures it
    return {**kept, "schema": SCHEMA_VERSION, "config_name": config.name, "config_path": str(config_path),
            "config_hash": config.hash, "config_text": config.text, "started_at": _now(), "finished_at": None,
            "git": meta_lib.git_commit(store.root), "packages": meta_lib.packages(), "cpu": meta_lib.cpu(),
            "workers": workers, "executor": executor, "scheduler": scheduler, "cells": cells, "cells_run": todo,
            "history": history}


def _now():
    return datetime.now(timezone.utc).isoformat(timespec="seconds")
