"""The records passed between the builders and the page: report options and one produced artifact."""
from dataclasses import dataclass, field


@dataclass
class Options:
    """What the user can choose about a report (CLI flags map one to one)."""
    paths_n: int = 6                     # N of the paths, table2, convergence, best-known check and findings
    iterations_n: int = 10               # N of fig3_iterations
    iterations_solver: str = "quasi-newton"
    terrain_seed: int | None = None      # instance of fig2/fig3 (default: the first one in the store)
    tau: float = 1e-3                    # Moré–Wild tolerance of success, the profiles and the gap figure
    reach_rtol: float = 1e-3             # "reached the best-known optimum" = within this relative excess
    grad_cost: float | None = None       # older stores without charged counts: value evaluations per gradient
    leave_one_out: bool = False          # judge each solver against the best of the others and the reference
    every_cell: bool = False             # also the stored cells the config of the store's last run does not have


@dataclass
class Artifact:
    """One figure or table of the report: its files, a caption, and a note when it was skipped or limited."""
    name: str
    kind: str                            # "figure" | "table"
    title: str
    caption: str = ""
    files: list = field(default_factory=list)
    note: str = ""
    html: str = ""                       # tables: the rendered HTML table shown on the page
    scope: str = ""                      # what the numbers cover: terrains, N, runs (coverage.covered)

    @property
    def skipped(self):
        """True when nothing was written (the note says why)."""
        return not self.files
