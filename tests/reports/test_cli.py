"""`roverbench report`: writes the report where asked, and exits 2 with a one-line message on bad input."""
import json

import pandas as pd

import roverbench.reports.build as report_build
from roverbench.bench.cli.main import main
from roverbench.reports.sections.fig_paths import fig2, fig3
from support.report_store import install_fake_problems, make_store


def test_report_command_writes_to_the_default_dir_with_the_options_given(tmp_path, monkeypatch, capsys):
    install_fake_problems(monkeypatch)
    # the figures the options reach: fig2 (--paths-n) and fig3 (--iterations-n); every figure: test_figures.py
    monkeypatch.setattr(report_build, "FIGURES", (fig2, fig3))
    store = make_store(tmp_path / "s", solvers=["quasi-newton", "sa"], ns=[6, 10], terrain_seeds=[0, 1])
    assert main(["report", str(store), "--paths-n", "10", "--iterations-n", "6", "--leave-one-out"]) == 0
    assert (store / "report" / "index.html").is_file()
    out = capsys.readouterr().out
    assert f"report: {store / 'report' / 'index.html'}" in out
    assert "fig2_paths               fig2_paths.png, fig2_paths.svg" in out          # written: its files
    manifest = json.loads((store / "report" / "report.json").read_text())
    assert manifest["options"]["leave_one_out"] and any(n.startswith("leave-one-out: ") for n in manifest["notes"])
    titles = {a["name"]: a["title"] for a in manifest["artifacts"]}
    assert titles["fig2_paths"] == "Optimal paths at N = 10 (paper Fig. 2)"        # --paths-n reached it
    assert "fig3_iterations          skipped: no iterates of quasi-newton at N = 6" in out   # skipped: why
    assert pd.read_csv(store / "report" / "table2.csv")["n"].tolist() == [10, 10]


def test_bad_input_exits_2_with_the_problem_named(tmp_path, capsys):
    assert main(["report", str(tmp_path / "nowhere")]) == 2
    assert "roverbench: error: no runs table in" in capsys.readouterr().err
    store = make_store(tmp_path / "s", solvers=["sqp"], ns=[6], terrain_seeds=[0], traces=False, iterates=False)
    assert main(["report", str(store), "--tau", "1.5"]) == 2
    assert "--tau must be in (0, 1), got 1.5" in capsys.readouterr().err
    assert main(["report", str(store), "--paths-n", "0"]) == 2
    assert "--paths-n must be >= 1, got 0" in capsys.readouterr().err
    assert main(["report", str(store), "--grad-cost", "-1"]) == 2
    assert "--grad-cost must be >= 0, got -1.0" in capsys.readouterr().err
    (store / "meta.json").write_text("{not json")
    assert main(["report", str(store)]) == 2
    assert "meta.json is not valid JSON" in capsys.readouterr().err


def test_options_the_store_does_not_match_are_errors_when_given_and_warnings_by_default(tmp_path, monkeypatch,
                                                                                        capsys):
    install_fake_problems(monkeypatch)
    store = make_store(tmp_path / "s", solvers=["quasi-newton", "sqp"], ns=[6, 10], terrain_seeds=[0], traces=False)
    for flags, message in ((["--paths-n", "7"], "--paths-n: N = 7 is not in the store (its N: 6, 10)"),
                           (["--iterations-n", "3"], "--iterations-n: N = 3 is not in the store (its N: 6, 10)"),
                           (["--iterations-solver", "foo"], "--iterations-solver: solver 'foo' is not in the store "
                                                            "(its solvers: quasi-newton, sqp)"),
                           (["--terrain-seed", "9"],
                            "--terrain-seed: terrain seed 9 is not in the store (its seeds: 0)")):
        assert main(["report", str(store), *flags]) == 2, flags
        err = capsys.readouterr().err
        assert err.startswith(f"roverbench: error: {message}") and err.count("\n") == 1, err
    assert not (store / "report").exists()
    other = make_store(tmp_path / "o", solvers=["sqp"], ns=[4, 8], terrain_seeds=[0], traces=False, iterates=False)
    monkeypatch.setattr(report_build, "FIGURES", ())   # the warnings and --out, not the figures (the test above)
    assert main(["report", str(other), "--out", str(tmp_path / "r")]) == 0     # --out: there, not in other/report
    assert (tmp_path / "r" / "index.html").is_file() and not (other / "report").exists()
    std = capsys.readouterr()
    assert f"report: {tmp_path / 'r' / 'index.html'}" in std.out
    err = std.err.splitlines()
    assert err == ["roverbench: warning: N = 6 is not in the store (its N: 4, 8); Table 2, the paths, the convergence "
                   "figure and the best-known check use N = 4",
                   "roverbench: warning: N = 10 is not in the store (its N: 4, 8); fig3 is skipped",
                   "roverbench: warning: solver 'quasi-newton' is not in the store (its solvers: sqp); fig3 is skipped"]
