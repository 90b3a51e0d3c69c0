"""`roverbench archive add STORE | list | report [NAME ...] | site`: a directory of stores to compare against, each cell
once."""
import sys
from pathlib import Path


def add_arguments(p):
    """The `archive` subcommand's actions and their arguments."""
    p.description = __doc__.split(": ", 1)[1]
    actions = p.add_subparsers(dest="action", required=True)
    add = actions.add_parser("add", help="add a finished store's cells of its last run's config (and their traces)")
    add.add_argument("store", type=Path, metavar="STORE")
    add.add_argument("--name", help="its name in the archive (default its config's name)")
    listing = actions.add_parser("list", help="the archived stores: machine, date, commit, libraries, cells")
    report = actions.add_parser("report", help="one report of archived stores (default all of them)")
    report.add_argument("names", nargs="*", metavar="NAME")
    report.add_argument("--out", type=Path, metavar="REPORT_DIR", help="output directory (default ARCHIVE/report)")
    site = actions.add_parser("site", help="the static results site: a leaderboard per problem class, a page per "
                              "solver, each store's report")
    site.add_argument("--out", type=Path, metavar="SITE_DIR", help="output directory (default ARCHIVE/site)")
    for action in (add, listing, report, site):
        action.add_argument("--archive", type=Path, metavar="DIR", help="the archive directory (default "
                            "results/archive)")
    p.set_defaults(func=handler)


def handler(args):
    """Run the action given."""
    return {"add": handle_add, "list": handle_list, "report": handle_report, "site": handle_site}[args.action](args)


def archive_of(args):
    from roverbench.bench.results.archive import DEFAULT_DIR
    return args.archive or DEFAULT_DIR


def handle_add(args):
    """Add the store; print what the archive holds of it."""
    from roverbench.bench.results import archive
    from roverbench.bench.results.contract import read_meta
    from roverbench.reports.data import scope
    keys, why = scope.config_keys(read_meta(args.store))
    if why:
        print(f"roverbench: warning: {args.store}: the config of its last run cannot be expanded here ({why}): "
              "every stored cell is added", file=sys.stderr)
    found = archive.add(archive_of(args), args.store, args.name, keep=keys)
    shared = ", ".join(f"{n} with {name}" for name, n in found["shared"].items())
    print(f"archived {args.store} as {found['name']!r}: {found['cells']} cell(s), {found['own']} new"
          + (f", {shared} already archived" if shared else "")
          + (f"; {found['left_out']} not in its last run's config left out" if found["left_out"] else ""))
    return 0


def handle_list(args):
    """One line per archived store."""
    from roverbench.bench.results import archive
    stores = archive.read_index(archive_of(args))["stores"]
    print(f"{'name':20s} {'cells':>6s} {'started':20s} {'commit':12s} {'machine':28s} libraries")
    for s in stores:
        print(f"{s['name']:20s} {s['cells']:6d} {str(s.get('started_at') or '–')[:19]:20s} "
              f"{(s.get('commit') or '–')[:12]:12s} {archive.machine_text({'cpu': s.get('machine')})[:28]:28s} "
              f"{archive.libraries(s)}")
    print(f"{len(stores)} store(s) in {archive_of(args)}")
    return 0


def handle_report(args):
    """The report of the named archived stores (all by default) through `roverbench report archive:NAME ...`."""
    from roverbench.bench.cli import report
    from roverbench.bench.cli.main import build_parser
    from roverbench.bench.results import archive
    where = archive_of(args)
    names = args.names or [s["name"] for s in archive.read_index(where)["stores"]]
    if not names:
        raise ValueError(f"archive {where} holds no stores")
    argv = ["report", *[f"archive:{name}" for name in names], "--archive", str(where),
            "--out", str(args.out or where / "report")]
    return report.handler(build_parser().parse_args(argv))


def handle_site(args):
    """Each archived store's report under SITE_DIR/reports/NAME, then the site's pages over all of them."""
    from roverbench.bench.results import archive
    from roverbench.reports import build_report
    from roverbench.reports.data.sources import archived_source
    from roverbench.reports.data.store import load_stores
    from roverbench.reports.site import build_site
    where = archive_of(args)
    out = args.out or where / "site"
    names = [s["name"] for s in archive.read_index(where)["stores"]]
    if not names:
        raise ValueError(f"archive {where} holds no stores")
    reports = {}
    for name in names:
        build_report(load_stores([archived_source(where, name, against=False)]), out / "reports" / name)
        reports[name] = f"reports/{name}/index.html"
    files = build_site(load_stores([archived_source(where, name, against=False) for name in names]), out, reports)
    print(f"site: {out / 'index.html'} ({len(files)} pages, {len(names)} store reports)")
    return 0
