"""Run metadata for meta.json: package versions, git commit, CPU, Python."""
import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path

PACKAGES = ("roverbench", "numpy", "scipy", "numba", "nlopt", "cvxpy", "clarabel", "osqp", "pandas", "pyarrow",
            "dask", "distributed")


def packages():
    """Installed version of each package the results depend on (None when absent)."""
    versions = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def git_commit(store=None, checkout=None):
    """{commit, dirty} of the checkout the harness runs from (or `checkout`; None outside a git checkout). Changes
    inside the store being written do not count: a committed store (the gate's baseline) is rewritten by its run."""
    root = Path(checkout or Path(__file__).resolve().parent.parent)
    exclude = [f":(exclude){Path(store).resolve()}"] if store is not None else []
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip()
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel"], capture_output=True,
                             text=True, timeout=10, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", top, "status", "--porcelain", "--untracked-files=no", "--", ".",
                                 *exclude], capture_output=True, text=True, timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": commit, "dirty": bool(status.strip())}


def cpu():
    """CPU model, logical core count, architecture and OS."""
    model = platform.processor() or None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"model": model, "count": os.cpu_count(), "machine": platform.machine(), "system": platform.platform()}
