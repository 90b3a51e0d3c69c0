"""`roverbench compare BASELINE CURRENT`: the regression gate (exit 0 clean, 1 regressed, 2 bad input)."""


def add_arguments(parser):
    from roverbench.bench.compare.thresholds import Thresholds  # the defaults shown in --help
    defaults = Thresholds()
    parser.description = ("Match the cells of two stores by content key and report, per solver and overall, quality, "
                          "status, cost and speed regressions, improvements and missing cells.")
    parser.add_argument("baseline", metavar="BASELINE_DIR")
    parser.add_argument("current", metavar="CURRENT_DIR")
    parser.add_argument("--rtol-time", type=float, default=defaults.rtol_time,
                        help="relative mission-time change that counts in a deterministic cell (default %(default)g)")
    parser.add_argument("--max-slowdown", type=float, default=defaults.max_slowdown,
                        help="report a solver as slower when its median calibrated solve-time ratio exceeds this; "
                             "speed is reported, never gated (default %(default)g)")
    parser.add_argument("--rtol-evals", type=float, default=defaults.rtol_evals,
                        help="relative nfev/ngev change that counts in a deterministic cell (default %(default)g)")
    parser.add_argument("--alpha", type=float, default=defaults.alpha,
                        help="family-wise significance level of the stochastic solvers' tests, Holm-corrected "
                             "(default %(default)g)")
    parser.add_argument("--min-effect", type=float, default=defaults.min_effect,
                        help="smallest relative shift of the mean over seeds, averaged one-sided over instances, "
                             "that counts (default %(default)g)")
    parser.add_argument("--success-tau", type=float, default=defaults.success_tau,
                        help="a stochastic run succeeds when f <= f_L + tau (f0 - f_L) (default %(default)g)")
    parser.add_argument("--fail-on-missing", action="store_true",
                        help="fail (exit 1) when a baseline cell is missing in current")
    parser.add_argument("--json", action="store_true", help="print the comparison as JSON")
    parser.set_defaults(func=handle)


def handle(args):
    from roverbench.bench.compare.comparison import compare_dirs
    from roverbench.bench.compare.format import render_json, render_text
    from roverbench.bench.compare.thresholds import Thresholds
    thresholds = Thresholds(rtol_time=args.rtol_time, rtol_evals=args.rtol_evals, max_slowdown=args.max_slowdown,
                            alpha=args.alpha, min_effect=args.min_effect, success_tau=args.success_tau)
    comparison = compare_dirs(args.baseline, args.current, thresholds, args.fail_on_missing)
    print(render_json(comparison) if args.json else render_text(comparison))
    return comparison.exit_code

