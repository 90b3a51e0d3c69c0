"""`roverbench reference`: t_ref, error estimate, path and straight time, as text or JSON; bad input exits 2."""
import json

import numpy as np

from roverbench.bench.cli.main import main


def test_reference_json_for_a_terrain_file(terrain_file, reference_cache_in_tmp, capsys):
    assert main(["reference", "--terrain", str(terrain_file), "--n", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["t_ref"] <= min(out["seeded_mission_time"], out["straight_time"])
    assert out["error_estimate"] < 5e-4 and out["details"]["exact"] is True
    path = np.array(out["path"])
    assert path.shape[1] == 2 and path[0, 0] == 0.0 and path[-1, 0] == 5000.0
    assert len(out["seeded_y"]) == 4


def test_reference_text_is_a_summary_and_the_path_only_on_request(reference_cache_in_tmp, capsys):
    args = ["reference", "--problem", "gaussian", "--seed", "1", "--param", "size_x=1000", "--param", "size_y=500"]
    assert main(args) == 0
    lines = dict(line.split(None, 1) for line in capsys.readouterr().out.splitlines())
    assert {"t_ref", "error_estimate", "straight_time", "vertices", "model"} <= set(lines) and "path" not in lines
    assert main(args + ["--path"]) == 0
    lines = dict(line.split(None, 1) for line in capsys.readouterr().out.splitlines())
    assert lines["path"].count("[") == int(lines["vertices"])


def test_reference_of_a_missing_file_exits_2(capsys):
    assert main(["reference", "--terrain", "/no/such/map.npz"]) == 2
    assert "not found" in capsys.readouterr().err


def test_reference_of_the_slope_limited_model_is_its_exact_graph(reference_cache_in_tmp, capsys):
    args = ["reference", "--problem", "gaussian", "--param", "size_x=1000", "--param", "size_y=500",
            "--vehicle", "model=slope-limited", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "slope-limited" and out["exact"] is True
    assert out["t_ref"] <= out["straight_time"] * (1 + 1e-9)
