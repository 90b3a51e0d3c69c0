"""The run's wall time is the whole command's: the CLI hands run() the moment main() started."""
import time

from roverbench.bench import run as run_lib
from roverbench.bench.cli.main import main
from support.harness import write_config


def test_run_counts_from_the_given_start(tmp_path):
    config = write_config(tmp_path / "grid.toml", ["active-set"])
    report = run_lib.run(config, out=tmp_path / "store", workers=1, started=time.monotonic() - 30.0)
    assert report.wall_time >= 30.0


def test_the_cli_passes_the_moment_main_started(tmp_path, monkeypatch):
    seen = {}

    def fake_run(config_path, **options):
        seen["started"], seen["called"] = options["started"], time.monotonic()
        return run_lib.RunReport(store=tmp_path, cells=0, ran=0, wall_time=0.0, job_time=0.0, slots=1)
    monkeypatch.setattr(run_lib, "run", fake_run)
    before = time.monotonic()
    assert main(["run", str(tmp_path / "grid.toml")]) == 0
    assert before <= seen["started"] <= seen["called"]
