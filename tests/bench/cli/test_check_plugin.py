"""`roverbench check-plugin`: the conformance checks, then the time per evaluation at the grid's size."""
from roverbench.testing import Timing
from support.cli import run_cli


def test_a_projection_is_the_time_per_charged_evaluation_times_the_budget():
    timing = Timing(n=8, m=1000, charged=400.0, seconds=2.0, budget=4000, timeout=10.0)
    assert timing.per_evaluation == 0.005 and timing.projected == 20.0 and timing.too_slow
    assert not Timing(8, 1000, 400.0, 2.0, 4000, None).too_slow


def test_check_plugin_times_at_the_configs_largest_n_and_warns_past_its_timeout(tmp_path, capsys):
    config = tmp_path / "grid.toml"
    config.write_text('n = [3, 5]\nm = 300\nsolvers = ["sqp"]\nbudget = "500*N"\ntimeout = 0.0001\n'
                      'reference = false\n[[problems]]\nsource = "gaussian"\n')
    code, out, err = run_cli(capsys, "check-plugin", "Nelder-Mead", "--config", config)
    assert code == 0 and "7 of 7 checks passed" in out
    assert "timing at N = 5, M = 300:" in out and "a whole budget of 2500 takes about" in out
    assert "warning: Nelder-Mead would pass the 0.0001 s cell timeout at N = 5" in err
