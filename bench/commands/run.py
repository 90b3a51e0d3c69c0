"""`roverbench run CONFIG`: run a grid of problems x N x solvers x seeds into a parquet store."""


def register(subparsers):
    parser = subparsers.add_parser("run", help="run a benchmark grid (TOML config) into a results store",
                                   description=__doc__.split(":", 1)[1].strip())
    parser.add_argument("config", help="grid config, e.g. bench/configs/seed.toml")
    parser.add_argument("--out", metavar="DIR", help="results store (default results/<config name>)")
    parser.add_argument("--workers", type=int, metavar="K", help="worker processes (default: the config's, 2)")
    parser.add_argument("--executor", choices=("local", "dask"), default="local",
                        help="local worker processes (default) or a Dask cluster")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="Dask scheduler, e.g. tcp://host:8786 (default: start a LocalCluster)")
    parser.add_argument("--force", action="store_true", help="rerun cells that are already in the store")
    parser.set_defaults(func=handler)


def handler(args):
    from roverbench.bench.run import run

    run(args.config, out=args.out, workers=args.workers, executor=args.executor,
        scheduler=args.scheduler, force=args.force)
    return 0
