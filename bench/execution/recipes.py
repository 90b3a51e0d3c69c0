"""Cluster recipes: a TOML file that says where Dask workers come from beyond this machine, an HPC scheduler
(SLURM, through dask-jobqueue) or Kubernetes (dask-kubernetes' operator), so that `roverbench run --cluster FILE`
starts them and `roverbench cluster-spec FILE` prints what would be submitted without submitting it.

Whatever the file says, every worker is one process with one thread (a cell is timed single-threaded, and cells
in one interpreter would share its lock) under a nanny (which restarts a worker the harness replaces), with the
BLAS / OpenMP / numba thread variables at 1; the workers must run the client's code and library versions (each is
checked when it joins, and refused if it differs). The file:

    kind = "slurm"              # or "kubernetes"
    workers = 16                # worker processes (`--workers` overrides)
    startup_limit = 1800        # s to wait for a first usable worker (a queue can be slow)
    [options]                   # the library's own keywords: SLURMCluster's, or make_cluster_spec's
    ...
"""
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from roverbench.bench.execution.worker import THREAD_VARS

EXTRA = "pip install 'roverbench[cluster]'"
LIBRARIES = {"slurm": "dask_jobqueue", "kubernetes": "dask_kubernetes"}
FIXED = {"slurm": ("processes", "n_workers", "nanny", "job_name"), "kubernetes": ("name", "n_workers")}
PLACEHOLDER = "tcp://SCHEDULER:8786"    # the scheduler address a job script shows when none is given
NAME = "roverbench"


class RecipeError(ValueError):
    """A cluster recipe that cannot be used: a bad file, an unknown kind, a missing library."""


@dataclass(frozen=True)
class Recipe:
    """A parsed cluster recipe: its kind, the worker processes to start, how long to wait for the first one, and
    the library's keywords."""
    kind: str
    workers: int
    startup_limit: float
    options: dict
    path: str


def load(path, workers=None):
    """The recipe in `path`; `workers` (from the command line) replaces its worker count."""
    try:
        data = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise RecipeError(f"{path}: no such cluster recipe") from None
    except tomllib.TOMLDecodeError as exc:
        raise RecipeError(f"{path}: not valid TOML ({exc})") from None
    unknown = set(data) - {"kind", "workers", "startup_limit", "options"}
    if unknown:
        raise RecipeError(f"{path}: unknown keys {', '.join(sorted(unknown))} (kind, workers, startup_limit, options)")
    kind = data.get("kind")
    if kind not in LIBRARIES:
        raise RecipeError(f"{path}: kind must be one of {', '.join(LIBRARIES)}, got {kind!r}")
    count = data.get("workers", 1) if workers is None else workers
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise RecipeError(f"{path}: workers must be an integer >= 1, got {count!r}")
    limit = data.get("startup_limit", 600)
    if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not limit > 0:
        raise RecipeError(f"{path}: startup_limit must be a positive number of seconds, got {limit!r}")
    options = data.get("options", {})
    if not isinstance(options, dict):
        raise RecipeError(f"{path}: options must be a table of the library's keywords, got {options!r}")
    fixed = sorted(set(options) & set(FIXED[kind]))
    if fixed:
        raise RecipeError(f"{path}: options {', '.join(fixed)} are set by roverbench (one thread per worker "
                          f"process, `workers` worker processes)")
    if kind == "slurm" and not (isinstance(options.get("cores"), int) and options["cores"] >= 1):
        raise RecipeError(f"{path}: options.cores must be an integer >= 1 (worker processes per SLURM job)")
    if kind == "kubernetes" and not isinstance(options.get("image"), str):
        raise RecipeError(f"{path}: options.image must name the container image with roverbench installed")
    return Recipe(kind, count, float(limit), options, str(path))


def _require_library(recipe):
    """The recipe's library is installed, or a RecipeError naming the extra."""
    try:
        __import__(LIBRARIES[recipe.kind])
    except ImportError:
        raise RecipeError(f"a {recipe.kind} cluster needs {LIBRARIES[recipe.kind].replace('_', '-')}: "
                          f"{EXTRA}") from None


def slurm_jobs(recipe):
    """SLURM jobs to submit: `cores` worker processes each, enough for `workers`."""
    return math.ceil(recipe.workers / recipe.options["cores"])


def _slurm_keywords(recipe):
    """SLURMCluster's keywords: one single-threaded worker process per core, under a nanny, with the thread
    variables exported before the workers start; the workers' `python` is the one the prologue puts first on
    PATH (the client's own path may not exist on the nodes)."""
    options = {"python": "python", **recipe.options}
    exports = [f"export {var}=1" for var in THREAD_VARS]
    options["job_script_prologue"] = [*options.get("job_script_prologue", []), *exports]
    return {**options, "processes": options["cores"], "nanny": True, "job_name": NAME}


def _kubernetes_spec(recipe):
    """The DaskCluster resource: `workers` pods of one single-threaded worker each, the thread variables set;
    `namespace` goes to its metadata."""
    from dask_kubernetes.operator import make_cluster_spec

    options = dict(recipe.options)
    env = {**options.pop("env", {}), **{var: "1" for var in THREAD_VARS}}
    namespace = options.pop("namespace", None)
    spec = make_cluster_spec(NAME, n_workers=recipe.workers, env=env, **options)
    for container in spec["spec"]["worker"]["spec"]["containers"]:
        container["args"] = [*container["args"], "--nthreads", "1"]
    if namespace is not None:
        spec["metadata"]["namespace"] = namespace
    return spec


def spec(recipe, scheduler=None):
    """What the recipe would submit, as text: SLURM's job script (for a scheduler at `scheduler`), or the
    Kubernetes DaskCluster resource as JSON (kubectl reads it); nothing is submitted."""
    _require_library(recipe)
    if recipe.kind == "slurm":
        from dask_jobqueue.slurm import SLURMJob

        job = SLURMJob(scheduler=scheduler or PLACEHOLDER, name=NAME, **_slurm_keywords(recipe))
        return (f"# {slurm_jobs(recipe)} job(s) like this one, {recipe.options['cores']} worker processes each\n"
                + job.job_script())
    return json.dumps(_kubernetes_spec(recipe), indent=2)


def start(recipe):
    """Start the recipe's cluster (jobs submitted, pods created): a dask cluster object whose workers join
    over the next seconds or minutes."""
    _require_library(recipe)
    if recipe.kind == "slurm":
        from dask_jobqueue import SLURMCluster

        cluster = SLURMCluster(**_slurm_keywords(recipe))
        cluster.scale(jobs=slurm_jobs(recipe))
        return cluster
    from dask_kubernetes.operator import KubeCluster

    return KubeCluster(custom_cluster_spec=_kubernetes_spec(recipe), namespace=recipe.options.get("namespace"))
