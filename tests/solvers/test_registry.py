"""Plugin discovery (built-in modules and entry points) and the variant-name syntax."""
import subprocess
import sys
import textwrap

import pytest

from roverbench import problems, solvers
from roverbench.bench.cell.solve import solve_one

PAPER = ["interior-point", "sqp", "active-set", "quasi-newton", "sa"]
SCIPY = ["L-BFGS-B", "TNC", "Nelder-Mead", "Powell", "COBYLA", "COBYQA", "dual_annealing",
         "differential_evolution", "direct"]


def test_every_builtin_module_plugin_is_registered():
    names = set(solvers.available())
    assert set(PAPER + SCIPY + ["nlopt", "scp"]) <= names
    assert solvers.available()["sa"].default_budget(6) == 3000 * 6          # Table 1
    assert solvers.available()["sqp"].default_budget(6) == 500 * 6


@pytest.mark.parametrize("spec, name, options", [
    ("nlopt:LD_MMA", "nlopt:LD_MMA", {"algorithm": "LD_MMA"}),
    ("sa[t0=50,cooling=0.9]", "sa[cooling=0.9,t0=50.0]", {"t0": 50.0, "cooling": 0.9}),
    ("nlopt:LD_MMA[xtol_rel=1e-8]", "nlopt:LD_MMA[xtol_rel=1e-08]", {"algorithm": "LD_MMA", "xtol_rel": 1e-8}),
    ("sa[ cycles = 4 , quench=false ]", "sa[cycles=4,quench=False]", {"cycles": 4, "quench": False}),
    ("nlopt", "nlopt:LD_SLSQP", {}),
])
def test_variant_names_resolve_to_options_and_one_canonical_name(spec, name, options):
    plugin, resolved = solvers.resolve(spec)
    assert solvers.canonical_name(plugin, resolved) == name
    assert {k: resolved[k] for k in options} == options
    again, same = solvers.resolve(name)
    assert same == resolved and again == plugin


@pytest.mark.parametrize("spec, message", [
    ("no-such", "unknown solver"), ("sa[t1=3]", "bad option"), ("sa[t0=hot]", "must be a float"),
    ("sa[cycles=2.5]", "must be a int"), ("sqp:fast", "no ':' selector"), ("nlopt:LD_NOPE", "unknown NLopt"),
    ("sa[cooling=1.5]", "cooling"), ("sa[cycles=inf]", "must be a int"), ("sqp[maxiter=1e400]", "must be a int"),
    ("sa[t0=1", "bad solver name"), ("scp[qp=NOPE]", "not installed"),
])
def test_bad_names_and_options_are_value_errors(spec, message):
    with pytest.raises(ValueError, match=message):
        solvers.resolve(spec)


@pytest.mark.parametrize("spec, gradient, stochastic", [
    ("nlopt:LD_MMA", True, False), ("nlopt:LN_BOBYQA", False, False), ("nlopt:GN_ISRES", False, True),
    ("nlopt:G_MLSL_LDS", True, False), ("nlopt:G_MLSL_LDS[local=LN_BOBYQA]", False, False),
    ("nlopt:G_MLSL", True, True),
])
def test_nlopt_metadata_follows_the_algorithm(spec, gradient, stochastic):
    plugin, _ = solvers.resolve(spec)
    assert (plugin.uses_gradient, plugin.stochastic) == (gradient, stochastic)


PACKAGE = textwrap.dedent('''
    """A throwaway third-party solver: coordinate steps halving on failure."""
    import numpy as np
    from roverbench.solvers import Plugin, SolverResult


    def _solve(objective, options, seed):
        y, value, step = objective.x0.copy(), objective.f(objective.x0), options["step"]
        for it in range(options["rounds"]):
            for i in range(objective.n):
                for sign in (1.0, -1.0):
                    trial = y.copy()
                    trial[i] = np.clip(trial[i] + sign * step, *[b[i] for b in objective.bounds])
                    trial_value = objective.f(trial)
                    if trial_value < value:
                        y, value = trial, trial_value
            step /= 2
        return SolverResult(y, value, True, "rounds done", options["rounds"])


    PLUGIN = Plugin("third-party-cd", "thirdparty", _solve, uses_gradient=False, handles_bounds=True,
                    options={"step": 200.0, "rounds": 4})
    CLASH = Plugin("SQP", "thirdparty", _solve, uses_gradient=False, handles_bounds=True)
''')


@pytest.fixture
def third_party(tmp_path, monkeypatch):
    """A package 'installed' the way pip leaves it: a module plus a dist-info declaring the entry point."""
    (tmp_path / "rb_thirdparty.py").write_text(PACKAGE)
    info = tmp_path / "rb_thirdparty-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: rb-thirdparty\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text(f"[{solvers.ENTRY_POINT_GROUP}]\ncd = rb_thirdparty:PLUGIN\n"
                                          "clash = rb_thirdparty:CLASH\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    solvers.refresh()
    yield
    monkeypatch.undo()
    solvers.refresh()


def test_an_entry_point_plugin_is_found_and_run(third_party):
    assert solvers.available()["third-party-cd"].family == "thirdparty"
    problem = problems.make("gaussian", n=3, m=200)
    outcome = solve_one(problem, "third-party-cd[rounds=2]")
    assert outcome.status == "converged"
    assert outcome.nfev == 1 + 2 * 3 * 2                    # x0 once, then 2 rounds x 3 coordinates x 2 signs
    assert outcome.evaluation["mission_time"] < problem.straight_time
    assert outcome.solver_name == "third-party-cd[rounds=2]"


def test_a_broken_entry_point_is_skipped_with_a_warning(third_party, tmp_path):
    """One package that fails to import (or exports a non-plugin) must not disable every solver."""
    info = next(tmp_path.glob("rb_thirdparty-*.dist-info"))
    (tmp_path / "rb_not_plugin.py").write_text("PLUGIN = 42\n")
    (info / "entry_points.txt").write_text(f"[{solvers.ENTRY_POINT_GROUP}]\ncd = rb_thirdparty:PLUGIN\n"
                                           "gone = rb_no_such_module:PLUGIN\nodd = rb_not_plugin:PLUGIN\n")
    solvers.refresh()
    with pytest.warns(UserWarning) as caught:
        found = solvers.available()
    assert "third-party-cd" in found and "sqp" in found
    messages = " ".join(str(w.message) for w in caught)
    assert "gone" in messages and "ModuleNotFoundError" in messages and "odd" in messages


def test_names_are_case_insensitive_and_typos_get_a_suggestion():
    plugin, options = solvers.resolve("SQP")
    assert solvers.canonical_name(plugin, options) == "sqp"
    with pytest.raises(ValueError, match="did you mean 'quasi-newton'"):
        solvers.resolve("quasi-newtn")
    assert solvers.origin("sqp").startswith("built in")


def test_a_plugin_taking_a_registered_name_is_skipped_with_both_origins_named(third_party):
    with pytest.warns(UserWarning, match=r"skipped solver 'SQP' from rb-thirdparty 1.0.*taken by 'sqp' from built in"):
        plugins = solvers.available()
    assert plugins["sqp"].family == "scipy" and "third-party-cd" in plugins
    assert solvers.origin("third-party-cd").startswith("rb-thirdparty 1.0")


def test_discovery_imports_no_cvxpy_until_scp_is_resolved():
    """Grids without scp pay nothing for cvxpy (0.3 s of import): it loads when scp is configured."""
    code = ("import sys\nfrom roverbench import solvers\nassert 'scp' in solvers.available()\n"
            "assert 'cvxpy' not in sys.modules\nsolvers.resolve('scp')\nassert 'cvxpy' in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_preset_names_option_values_and_given_options_override_it():
    plugin = solvers.Plugin("t-presets", "test", lambda objective, options, seed: None, uses_gradient=False,
                    handles_bounds=True, options={"a": 1.0, "b": 2.0, "preset": "default"},
                    presets={"tuned": {"a": 5.0}})
    tuned = solvers.resolve(plugin)[1] | {"preset": "tuned", "a": 5.0}
    assert solvers.canonical_name(plugin, tuned) == "t-presets[preset=tuned]"
    assert solvers.canonical_name(plugin, tuned | {"b": 3.0}) == "t-presets[b=3.0,preset=tuned]"
    assert solvers.canonical_name(plugin, {"a": 5.0, "b": 2.0, "preset": "default"}) == "t-presets[a=5.0]"
    options = solvers.resolve("dual_annealing[preset=tuned,visit=2.5]")[1]
    assert options["preset"] == "tuned" and options["visit"] == 2.5
    with pytest.raises(ValueError, match="unknown preset 'fast' of solver 'dual_annealing'; presets: default, tuned"):
        solvers.resolve("dual_annealing[preset=fast]")
