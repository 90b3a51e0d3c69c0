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
                        help="a solver is slower beyond this solve-time ratio: gated with --ab, else reported "
                             "(default %(default)g)")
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
    parser.add_argument("--min-success-drop", type=float, default=defaults.min_success_drop,
                        help="smallest change of a stochastic solver's success rate (a fraction of its runs) that "
                             "counts (default %(default)g)")
    parser.add_argument("--fail-on-missing", action="store_true",
                        help="fail (exit 1) when a baseline cell is missing in current")
    parser.add_argument("--across-versions", action="store_true",
                        help="pair cells by problem, solver, budget, seed and gradient whatever their plugin versions "
                             "(two versions of one solver; the CI gate pairs by full key)")
    parser.add_argument("--ab", action="store_true",
                        help="time the baseline's revision (its meta.json's clean commit) and this checkout on the "
                             "matched cells in this run, interleaved, and gate speed on that A/B")
    parser.add_argument("--ab-repetitions", type=int, default=5, help="timings of each cell on each side")
    parser.add_argument("--ab-revision", help="the baseline revision to time instead of the one meta.json names")
    parser.add_argument("--json", action="store_true", help="print the comparison as JSON")
    parser.set_defaults(func=handle)


def handle(args):
    from roverbench.bench.compare.comparison import compare_dirs
    from roverbench.bench.compare.format import render_json, render_text
    from roverbench.bench.compare.thresholds import Thresholds
    thresholds = Thresholds(rtol_time=args.rtol_time, rtol_evals=args.rtol_evals, max_slowdown=args.max_slowdown,
                            alpha=args.alpha, min_effect=args.min_effect, success_tau=args.success_tau,
                            min_success_drop=args.min_success_drop)
    if args.ab_repetitions < 1:
        raise ValueError(f"--ab-repetitions must be >= 1, got {args.ab_repetitions}")
    ab = {"repetitions": args.ab_repetitions, "revision": args.ab_revision} if args.ab else None
    comparison = compare_dirs(args.baseline, args.current, thresholds, args.fail_on_missing, ab,
                              args.across_versions)
    print(render_json(comparison) if args.json else render_text(comparison))
    return comparison.exit_code

