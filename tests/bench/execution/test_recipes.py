"""Cluster recipes: the shipped SLURM and Kubernetes recipes render what they would submit (one thread per worker
process, the thread variables at 1), bad recipes are one line, and `run --cluster` runs a grid on the recipe's
cluster."""
import io
import json
from pathlib import Path

import pytest

from roverbench.bench.cli import main as cli
from roverbench.bench.execution import recipes
from roverbench.bench.execution.worker import THREAD_VARS
from roverbench.bench.run import run
from support.harness import runs, write_config

CLUSTERS = Path(__file__).parents[3] / "bench" / "configs" / "clusters"


def test_the_slurm_recipe_renders_a_job_script_of_single_threaded_workers(capsys):
    pytest.importorskip("dask_jobqueue")
    recipe = recipes.load(CLUSTERS / "slurm.toml")
    assert (recipe.kind, recipe.workers, recipe.options["cores"], recipes.slurm_jobs(recipe)) == ("slurm", 32, 8, 4)
    assert cli.main(["cluster-spec", str(CLUSTERS / "slurm.toml"), "--workers", "20",
                     "--scheduler", "tcp://10.1.2.3:8786"]) == 0
    script = capsys.readouterr().out
    assert script.startswith("# 3 job(s) like this one, 8 worker processes each")     # 20 workers: ceil(20 / 8)
    lines = script.splitlines()
    assert {"#SBATCH -J roverbench", "#SBATCH -p compute", "#SBATCH --cpus-per-task=8", "#SBATCH -t 02:00:00",
            "#SBATCH --hint=nomultithread"} <= set(lines)
    [command] = [line for line in lines if "dask_worker" in line]
    assert command.startswith("python -m distributed.cli.dask_worker tcp://10.1.2.3:8786 ")
    assert {"--nthreads 1", "--nworkers 8", "--nanny"} <= {" ".join(p) for p in zip(command.split(),
                                                                                    command.split()[1:])} | {"--nanny"}
    before = lines[:lines.index(command)]
    assert "source ~/roverbench/.venv/bin/activate" in before
    assert all(f"export {var}=1" in before for var in THREAD_VARS)


def test_the_kubernetes_recipe_renders_a_dask_cluster_of_single_threaded_pods(capsys):
    pytest.importorskip("dask_kubernetes")
    assert cli.main(["cluster-spec", str(CLUSTERS / "kubernetes.toml")]) == 0
    spec = json.loads(capsys.readouterr().out)
    assert (spec["kind"], spec["metadata"]) == ("DaskCluster", {"name": "roverbench", "namespace": "roverbench"})
    worker = spec["spec"]["worker"]
    assert worker["replicas"] == 16
    [container] = worker["spec"]["containers"]
    assert container["image"] == "registry.example.org/roverbench:0.1.0"
    assert container["args"][-2:] == ["--nthreads", "1"] and container["args"][0] == "dask-worker"
    assert {e["name"]: e["value"] for e in container["env"]} == {var: "1" for var in THREAD_VARS}
    assert container["resources"]["limits"] == {"cpu": "1", "memory": "2Gi"}


@pytest.mark.parametrize("text, message", [
    ('kind = "pbs"', "kind must be one of slurm, kubernetes, got 'pbs'"),
    ('kind = "slurm"\n[options]\ncores = 4\nprocesses = 2', "options processes are set by roverbench"),
    ('kind = "slurm"\nworkers = 0\n[options]\ncores = 4', "workers must be an integer >= 1, got 0"),
    ('kind = "slurm"', "options.cores must be an integer >= 1"),
    ('kind = "kubernetes"', "options.image must name the container image"),
    ('kind = "slurm"\nqueue = "x"', "unknown keys queue"),
    ('kind = "slurm"\nstartup_limit = -1\n[options]\ncores = 1', "startup_limit must be a positive number"),
    ('kind = "slurm"\noptions = 3', "options must be a table of the library's keywords, got 3"),
    ("kind = ", "not valid TOML"),
])
def test_a_bad_recipe_is_one_line_naming_the_problem_and_exit_2(tmp_path, capsys, text, message):
    path = tmp_path / "recipe.toml"
    path.write_text(text)
    assert cli.main(["cluster-spec", str(path)]) == 2
    error = capsys.readouterr().err.strip()
    assert message in error and len(error.splitlines()) == 1


def test_a_recipe_without_its_library_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(recipes.LIBRARIES, "slurm", "roverbench_no_such_module")
    path = tmp_path / "recipe.toml"
    path.write_text('kind = "slurm"\n[options]\ncores = 2\n')
    with pytest.raises(recipes.RecipeError, match=r"pip install 'roverbench\[cluster\]'"):
        recipes.spec(recipes.load(path))


def test_run_with_a_recipe_runs_the_grid_on_the_cluster_it_starts(tmp_path, monkeypatch):
    """The recipe's cluster (here a local one in its place: no SLURM on this machine) runs the grid: its worker
    count is the recipe's unless --workers says otherwise, and the run ends the cluster it started."""
    from distributed import LocalCluster

    started, asked = [], []

    def start(recipe):
        asked.append(recipe.workers)
        started.append(LocalCluster(n_workers=recipe.workers, threads_per_worker=1, host="127.0.0.1",
                                    dashboard_address=None))
        return started[-1]
    monkeypatch.setattr(recipes, "start", start)
    path = tmp_path / "recipe.toml"
    path.write_text('kind = "slurm"\nworkers = 2\nstartup_limit = 60\n[options]\ncores = 2\n')
    config = write_config(tmp_path / "grid.toml", ["sqp", "quasi-newton"], n=(3, 4))
    report = run(config, out=tmp_path / "store", executor="dask", cluster=path, stream=io.StringIO(),
                 out_stream=io.StringIO())
    assert report.ran == 4 and asked == [2] and started[0].status.name == "closed"     # the recipe's workers
    assert sorted(runs(tmp_path / "store").solver) == ["quasi-newton", "quasi-newton", "sqp", "sqp"]
    run(config, out=tmp_path / "three", executor="dask", cluster=path, workers=3, stream=io.StringIO(),
        out_stream=io.StringIO())
    assert asked == [2, 3]                                  # --workers replaces the recipe's count
    with pytest.raises(ValueError, match="--cluster needs --executor dask and no --scheduler"):
        run(config, out=tmp_path / "other", executor="dask", scheduler="tcp://127.0.0.1:1", cluster=path)
