"""The command-line arguments the two robustness suites share (ipopt_oracle.py, fig2_suite.py): which instances,
where the JSON goes, and which of kido's options to run with."""

#: kido's SolverOptions a suite can be run with, as --barrier-update / --line-search-method.
KIDO_OPTIONS = {"barrier_update": ("monotone", "adaptive"), "line_search_method": ("merit", "filter")}


def add_suite_arguments(parser, json_help):
    parser.add_argument("--instances", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0, help="first seed (instances are seed, seed+1, ...)")
    parser.add_argument("--json", help=json_help)
    parser.add_argument("--quiet", action="store_true", help="no per-instance progress lines")
    for option, choices in KIDO_OPTIONS.items():
        parser.add_argument(
            "--" + option.replace("_", "-"), choices=choices, help=f"kido's {option} (default: kido's)"
        )


def kido_options(args):
    """The SolverOptions attributes given on the command line, or None for kido's defaults."""
    return {option: getattr(args, option) for option in KIDO_OPTIONS if getattr(args, option)} or None
