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


def git_commit():
    """{commit, dirty} of the checkout the harness runs from (None outside a git checkout)."""
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                capture_output=True, text=True, timeout=10, check=True).stdout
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
