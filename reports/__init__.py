"""Reports of a results store: the paper's figures and tables, convergence, profiles, as an offline HTML page."""
from .artifact import Artifact, Options
from .build import build_report
from .store import ReportError, load_store

__all__ = ["Artifact", "Options", "ReportError", "build_report", "load_store"]
