"""`roverbench cluster-spec RECIPE`: print what a cluster recipe would submit (a SLURM job script, a Kubernetes
DaskCluster resource), without submitting it."""


def add_arguments(parser):
    parser.description = __doc__.split(":", 1)[1].strip()
    parser.add_argument("recipe", help="cluster recipe, e.g. bench/configs/clusters/slurm.toml")
    parser.add_argument("--workers", type=int, metavar="K", help="worker processes (default: the recipe's)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="the scheduler address a SLURM job script names (default: a placeholder; `run "
                             "--cluster` fills in its own)")
    parser.set_defaults(func=handler)


def handler(args):
    from roverbench.bench.execution import recipes

    print(recipes.spec(recipes.load(args.recipe, args.workers), scheduler=args.scheduler))
    return 0
