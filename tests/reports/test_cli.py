"""`roverbench report`: writes the report where asked, and exits 2 with a one-line message on bad input."""
import pandas as pd

from roverbench.bench.cli.main import main
from support.report_store import install_fake_problems, make_store


def test_report_command_writes_to_default_and_chosen_dirs(tmp_path, monkeypatch, capsys):
    install_fake_problems(monkeypatch)
    store = make_store(tmp_path / "s", solvers=["quasi-newton", "sa"], ns=[6, 10], terrain_seeds=[0, 1])
    assert main(["report", str(store)]) == 0
    assert (store / "report" / "index.html").is_file()
    out = capsys.readouterr().out
    assert f"report: {store / 'report' / 'index.html'}" in out and "fig3_iterations          fig3_iterations.png" in out
    assert main(["report", str(store), "--out", str(tmp_path / "r"), "--paths-n", "10", "--iterations-n", "6"]) == 0
    out = capsys.readouterr().out
    assert "fig3_iterations          skipped: no iterates of quasi-newton at N = 6" in out
    assert pd.read_csv(tmp_path / "r" / "table2.csv")["n"].tolist() == [10, 10]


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
    assert main(["report", str(other)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["roverbench: warning: N = 6 is not in the store (its N: 4, 8); Table 2, the paths, the convergence "
                   "figure and the best-known check use N = 4",
                   "roverbench: warning: N = 10 is not in the store (its N: 4, 8); fig3 is skipped",
                   "roverbench: warning: solver 'quasi-newton' is not in the store (its solvers: sqp); fig3 is skipped"]
