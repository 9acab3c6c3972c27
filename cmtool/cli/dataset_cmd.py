"""``cmtool dataset SPEC.toml -o OUT_DIR``: generate a labelled synthetic-fault dataset."""

from __future__ import annotations

import argparse
from typing import Any

from ..recording import one_line
from ._common import plain_int, show_progress

__all__ = ["add_parser", "run"]

NAME = "dataset"


def _jobs(text: str) -> int:
    value = plain_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_parser(subparsers: Any, parents: list[argparse.ArgumentParser]) -> None:
    """Add the ``dataset`` subcommand."""
    p = subparsers.add_parser(
        NAME, parents=parents,
        help="simulate a labelled synthetic-fault dataset from a TOML spec",
        description="Simulate every sample of a dataset spec (see docs/dataset.md) into "
                    "compressed HDF5 shards, with labels.csv and manifest.json, on local "
                    "processes or a Dask cluster. The spec is checked completely before any "
                    "work starts; an interrupted run is completed with --resume.",
    )
    p.add_argument("spec", metavar="SPEC.toml", help="dataset spec (TOML)")
    p.add_argument("-o", "--out", required=True, metavar="OUT_DIR",
                   help="output folder: new, empty, or an interrupted run with --resume")
    p.add_argument("--jobs", type=_jobs, default=None, metavar="N",
                   help="local worker processes (default: the CPUs this process may use; "
                        "1 = in process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on the Dask distributed cluster at ADDRESS "
                        "(tcp://HOST:PORT); OUT_DIR must be visible to its workers")
    p.add_argument("--resume", action="store_true",
                   help="complete an interrupted run: keep the shards that match the "
                        "manifest, compute only the missing ones")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool dataset``."""
    from ..dataset import generate_dataset, load_spec
    from ._monitor_args import refuse_jobs_with_scheduler

    refuse_jobs_with_scheduler(args)
    # OUT_DIR (a dataset there without --resume) and the size: before the plan
    spec = load_spec(args.spec, out_dir=args.out, resume=args.resume)
    bars: list[Any] = []

    def progress(done: int, total: int) -> None:
        if not show_progress(args):
            return
        if not bars:  # created at the first call: shards kept by --resume are initial
            from tqdm import tqdm

            bars.append(tqdm(total=total, initial=done, unit="rec", desc=spec.name,
                             dynamic_ncols=True))
        bars[0].update(done - bars[0].n)

    try:
        result = generate_dataset(spec, args.out, jobs=args.jobs, scheduler=args.scheduler,
                                  resume=args.resume, progress=progress)
    finally:
        for bar in bars:
            bar.close()
    if not args.quiet:
        # the folder as typed, as the other commands echo their paths (result.out_dir is
        # absolute)
        where = f"{result.n_samples} samples in {result.n_shards} shards in {args.out}"
        if not result.computed_shards:  # a rate of 0.0 samples/s said nothing
            print(one_line(f"{where}: nothing left to do, every shard was kept from the "
                           "earlier run"))
            return 0
        reused = f", {len(result.reused_shards)} kept from the earlier run" \
            if result.reused_shards else ""
        print(one_line(f"{where} ({len(result.computed_shards)} computed{reused}; "
                       f"{result.samples_per_second:.1f} samples/s, {result.engine} engine)"))
    return 0
