"""`roverbench solvers`: every registered solver plugin and its metadata."""
import json


def add_arguments(parser):
    parser.add_argument("--json", action="store_true", help="print one JSON list")
    parser.set_defaults(func=run)


def describe(plugin):
    """The plugin's metadata as a JSON-able dict."""
    from roverbench import solvers
    return {"name": plugin.name, "family": plugin.family, "uses_gradient": plugin.uses_gradient,
            "handles_bounds": plugin.handles_bounds, "handles_constraints": plugin.handles_constraints,
            "constraint_mode": "native" if plugin.handles_constraints else "penalty",
            "uses_reference": plugin.uses_reference,
            "stochastic": plugin.stochastic, "budget": f"{plugin.evals_per_n}*N", "version": plugin.version,
            "selector": plugin.selector, "options": dict(plugin.options), "presets": dict(plugin.presets),
            "budget_driven": plugin.budget_driven, "doc": plugin.doc,
            "origin": solvers.origin(plugin.name)}


def run(args):
    from roverbench import solvers
    rows = [describe(p) for _, p in sorted(solvers.available().items(), key=lambda item: item[0].lower())]
    if args.json:
        print(json.dumps(rows))
        return 0
    flags = [("uses_gradient", "grad"), ("handles_bounds", "bounds"), ("stochastic", "stoch"),
             ("uses_reference", "ref")]
    width = max(len(r["name"]) for r in rows)
    print(f"{'name':<{width}}  {'family':<10}  {'budget':<7}  {'grad bounds stoch ref':<21}  {'zones':<7}  "
          "version / doc")
    for r in rows:
        marks = " ".join(f"{'yes' if r[key] else '-':<{len(label)}}" for key, label in flags)
        print(f"{r['name']:<{width}}  {r['family']:<10}  {r['budget']:<7}  {marks:<21}  {r['constraint_mode']:<7}  "
              f"{r['version']}  {r['doc']}")
        if not r["origin"].startswith("built in"):
            print(f"{'':<{width}}  from {r['origin']}")
        options = ", ".join(f"{k}={v}" for k, v in r["options"].items())
        if options:
            selector = f" ({r['selector']} via name:VALUE)" if r["selector"] else ""
            print(f"{'':<{width}}  options{selector}: {options}")
        for preset, values in r["presets"].items():
            settings = ", ".join(f"{k}={v}" for k, v in values.items()) or "(the defaults)"
            print(f"{'':<{width}}  {r['name']}[preset={preset}]: {settings}")
    return 0
