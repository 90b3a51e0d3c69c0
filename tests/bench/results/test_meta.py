"""meta.json's git state: a run that rewrites a committed store (the gate's baseline) does not make its own
checkout dirty; any other change does."""
import subprocess

from roverbench.bench.results.meta import git_commit


def git(repo, *args):
    subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True)


def test_changes_inside_the_store_being_written_do_not_make_the_checkout_dirty(tmp_path):
    repo = tmp_path / "repo"
    (repo / "baselines" / "quick").mkdir(parents=True)
    (repo / "baselines" / "quick" / "part.parquet").write_text("old")
    (repo / "code.py").write_text("x = 1\n")
    git(repo, "init", "-q")
    git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "add", ".")
    git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c")
    store = repo / "baselines" / "quick"
    (store / "part.parquet").unlink()                                # the baseline rewritten by its run
    assert git_commit(store, checkout=repo)["dirty"] is False
    assert git_commit(checkout=repo)["dirty"] is True                 # without the store excluded it is a change
    (repo / "code.py").write_text("x = 2\n")
    assert git_commit(store, checkout=repo)["dirty"] is True
