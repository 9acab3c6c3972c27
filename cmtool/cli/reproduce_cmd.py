"""``cmtool reproduce``: rerun the seed paper's validation and parameter study."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._atomic import check_output_path
from ..exceptions import InvalidParameterError
from ._common import plain_int, seed_int, show_progress


def add_parser(subparsers: Any, parents: list[argparse.ArgumentParser]) -> None:
    """Register ``reproduce``."""
    p = subparsers.add_parser(
        "reproduce", parents=parents,
        help="reproduce the seed paper: Table 2, Figs. 9-13 and a claims table",
        description="Simulate the seed paper's validation cases (Table 2, Figs. 9-11) and "
                    "its SR studies (Figs. 12-13) with cmtool's model, and write PNG "
                    "figures and report.md, with a table of the paper's claims against "
                    "what the model gives. The full run takes about a minute on 2 cores.",
    )
    p.add_argument("-o", "--output", default="cmtool-reproduce", metavar="DIR",
                   help="folder for report.md and the figures (default: cmtool-reproduce)")
    p.add_argument("--quick", action="store_true",
                   help="coarser grids and shorter signals (about 10 s on 2 cores)")
    p.add_argument("--workers", type=plain_int, default=2, metavar="N",
                   help="worker processes (default 2; 1 runs in this process)")
    p.add_argument("--seed", type=seed_int, default=None, metavar="N",
                   help="root seed of the simulations, 0 to 2**63 - 1 (default 20261213)")
    p.add_argument("--contact", choices=("paper", "realistic", "both"), default="paper",
                   help="the paper's dry undamped contact (default), the default model's "
                        "realistic one (EHL film, contact damping, waviness), or both, with "
                        "their claims side by side (about three times as long)")
    p.add_argument("--no-figures", action="store_true", help="write report.md only")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the report and figures of an earlier run in DIR")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the reproduction and write the report; print its path."""
    from ..reproduce import ReproduceConfig, contact_params, run_reproduction, write_report
    from ..reproduce._report import FIGURES

    if args.output == "":  # Path('') is the working folder: the files would land there
        raise InvalidParameterError("The output folder is '': name a folder.")
    out = Path(args.output)
    if out.exists() and not out.is_dir():  # fail before a minute of simulation
        raise InvalidParameterError(f"Invalid value for the '-o/--output' parameter. Allowed "
                                    f"values are folders, but got the file {str(out)!r} "
                                    "instead.")
    if out.is_dir():  # the files this run writes: refused, like every output, if they exist
        names = ["report.md"] + ([] if args.no_figures else [f for f, _ in FIGURES.values()])
        for name in names:
            check_output_path(out / name, overwrite=args.overwrite)
    else:  # a folder to be made: its parent must be a folder, as for any output
        check_output_path(out)
    changes: dict[str, Any] = {} if args.seed is None else {"seed": args.seed}
    first = "realistic" if args.contact == "realistic" else "paper"
    make = ReproduceConfig.quick if args.quick else ReproduceConfig.full
    config = make(params=contact_params(first), **changes)
    enabled = show_progress(args)
    bar: Any = None

    def progress(done: int, total: int) -> None:
        nonlocal bar
        if not enabled:
            return
        if bar is None:
            from tqdm import tqdm

            bar = tqdm(total=total, unit="sim", desc="cmtool reproduce", leave=False)
        bar.n = done
        bar.refresh()

    try:
        result = run_reproduction(config, workers=args.workers, progress=progress)
        compare = None
        if args.contact == "both":
            if bar is not None:
                bar.close()
                bar = None
            compare = run_reproduction(config.replace(params=contact_params("realistic")),
                                       workers=args.workers, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    # without --overwrite, a file made under one of the names during the run is kept
    report = write_report(result, args.output, figures=not args.no_figures, compare=compare,
                          overwrite=args.overwrite)
    if not args.quiet:
        n = result.n_simulations + (0 if compare is None else compare.n_simulations)
        seconds = result.run_time + (0.0 if compare is None else compare.run_time)
        from ..recording import one_line  # a path may hold a newline: escaped as on stderr

        print(one_line(f"{report} ({n} simulations in {seconds:.1f} s)"))
    return 0
