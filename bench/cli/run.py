"""`roverbench run CONFIG`: run a grid of problems x N x solvers x seeds into a parquet store."""


def add_arguments(parser):
    parser.description = __doc__.split(":", 1)[1].strip()
    parser.add_argument("config", help="grid config, e.g. bench/configs/seed.toml")
    parser.add_argument("--out", metavar="DIR", help="results store (default results/<config name>)")
    parser.add_argument("--workers", type=int, metavar="K", help="worker processes (default: the config's, 2)")
    parser.add_argument("--executor", choices=("local", "dask"), default="local",
                        help="local worker processes (default) or a Dask cluster")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="Dask scheduler, e.g. tcp://host:8786 (default: start a LocalCluster)")
    parser.add_argument("--cluster", metavar="RECIPE",
                        help="start Dask workers from a cluster recipe (SLURM or Kubernetes), e.g. "
                             "bench/configs/clusters/slurm.toml; implies --executor dask")
    parser.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                        help="seconds to reach --scheduler before the run gives up")
    parser.add_argument("--force", action="store_true", help="rerun cells that are already in the store")
    parser.add_argument("--keep-errors", action="store_true",
                        help="do not retry the cells stored as `error` (a rerun retries them by default)")
    parser.add_argument("--retry-timeouts", action="store_true", help="retry the cells stored as `timeout` too")
    parser.add_argument("--keep-stale", action="store_true",
                        help="keep cells a plugin ran before its source changed without a version bump (a rerun "
                             "runs them again by default)")
    parser.set_defaults(func=handler)


def handler(args):
    """Exit code 0, or 1 when the environment failed some cells (not stored; a rerun retries them)."""
    if args.cluster is not None:
        args.executor = "dask"
    from roverbench.bench.run import run

    report = run(args.config, out=args.out, workers=args.workers, executor=args.executor,
                 scheduler=args.scheduler, force=args.force, keep_errors=args.keep_errors,
                 retry_timeouts=args.retry_timeouts, connect_timeout=args.connect_timeout, keep_stale=args.keep_stale,
                 started=getattr(args, "started", None), cluster=args.cluster)
    return 1 if report.not_stored else 0
