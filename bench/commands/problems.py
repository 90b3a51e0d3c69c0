"""`roverbench problems`: the registered terrain sources and their parameters."""
from roverbench import problems


def register(sub):
    parser = sub.add_parser("problems", help="list terrain sources and their parameters")
    parser.set_defaults(func=run)


def run(args):
    for name, source in sorted(problems.sources().items()):
        print(f"{name}: {source.doc}")
        for key, default in source.params.items():
            print(f"    {key} = {default!r}")
    return 0
