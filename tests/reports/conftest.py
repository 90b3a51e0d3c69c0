"""The report of the full synthetic store, built once for every report test that only reads it."""
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from roverbench.reports import build_report
from support.report_store import install_fake_problems, make_store


@dataclass
class BuiltReport:
    store: Path          # the store (make_store's defaults)
    out: Path            # its report, in the default place (store/report)
    artifacts: dict      # name -> Artifact, as build_report returned them
    calls: list          # (source, n, params) of every problems.make the build made

    def copy_to(self, where):
        """A private copy of the report directory, for a test that writes into it; returns its path."""
        shutil.copytree(self.out, where)
        return where


@pytest.fixture(scope="session")
def full_report(tmp_path_factory):
    """build_report on make_store(...) with its defaults (every solver, N = 3, 6, 10, terrains 0-2, traces, iterates,
    reference columns, meta.json) and the fake problems. Shared: read it, copy it before writing (copy_to)."""
    calls = []
    with pytest.MonkeyPatch.context() as patch:
        install_fake_problems(patch, calls)
        store = make_store(tmp_path_factory.mktemp("full-report") / "s")
        artifacts = build_report(store)
    return BuiltReport(store, store / "report", {a.name: a for a in artifacts}, calls)
