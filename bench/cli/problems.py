"""`roverbench problems`: the registered terrain sources and the vehicle models, with their parameters."""
from dataclasses import fields


def add_arguments(parser):
    parser.set_defaults(func=run)


def run(args):
    from roverbench import problems
    from roverbench.problems.vehicle import VEHICLES
    for name, source in sorted(problems.sources().items()):
        print(f"{name}: {source.doc}")
        for key, default in source.params.items():
            print(f"    {key} = {default!r}")
    print("\nvehicle models (--vehicle model=NAME --vehicle KEY=VALUE, TOML vehicle = {model = \"NAME\", ...}):")
    for name, model in VEHICLES.items():
        print(f"{name}{' (default)' if name == 'seed' else ''}: {model.__doc__}")
        derived = model().derived()
        for f in fields(model):
            default = f"{f.default!r} (= {derived[f.name]:.6g})" if f.name in derived else repr(f.default)
            print(f"    {f.name} = {default} [{f.metadata['unit']}]  {f.metadata['doc']}")
    return 0
