"""Reports of a results store: the paper's figures and tables, convergence, profiles, as an offline HTML page."""
from roverbench.reports.artifact import Artifact, Options
from roverbench.reports.build import build_report
from roverbench.reports.data.sources import ReportError
from roverbench.reports.data.store import load_store

__all__ = ["Artifact", "Options", "ReportError", "build_report", "load_store"]
