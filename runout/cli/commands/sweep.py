"""Run a parameter sweep of a point-mass scene: a base scene plus lists, ranges or Latin-hypercube samples.

All members run in one parallel numba kernel; with --scheduler ADDRESS (or --workers N for a local
cluster) chunks of members run on Dask distributed workers, with results identical to the single-process
run. Products: results.csv (results.parquet with pyarrow), reach_probability.tif, max_speed_p*.tif,
sweep.png and sweep_summary.json. See docs/pointmass.md for the file format.
"""

from __future__ import annotations

NAME = "sweep"
HELP = "run a parameter sweep (ensemble) of a point-mass scene"
ORDER = 15

#: seconds to wait for a Dask scheduler before giving up with one line
SCHEDULER_TIMEOUT_S = 5


def configure(parser) -> None:
    parser.add_argument("sweep", help="sweep file (TOML)")
    parser.add_argument("--out", default=None, help="output directory (default: the sweep's output.directory)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run chunks on this Dask distributed scheduler (e.g. tcp://host:8786)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="start a local Dask cluster with N worker processes and run chunks on it")


def _client(args):
    if args.scheduler is None and args.workers is None:
        return None, None
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from runout.errors import InputError

    if args.scheduler is not None and args.workers is not None:
        raise InputError("--scheduler and --workers exclude each other (a scheduler has its own workers)")
    try:
        # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
        from distributed import Client, LocalCluster
    except ImportError:
        option = "--scheduler" if args.scheduler is not None else "--workers"
        raise InputError(f"{option} needs Dask distributed, which is not installed; install it with "
                         "pip install 'runout[dask]' (or: pip install 'dask[distributed]')") from None
    if args.workers is not None:
        if args.workers < 1:
            raise InputError(f"--workers {args.workers}: expected an integer >= 1")
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(args.scheduler, timeout=f"{SCHEDULER_TIMEOUT_S}s"), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler {args.scheduler}: no Dask scheduler answered within {SCHEDULER_TIMEOUT_S} s "
                         f"({type(exc).__name__}); start one (dask scheduler) or leave out --scheduler") from None


def run(args) -> int:
    # lazy: a command imports what it needs when it runs (start-up speed; thread settings before numpy)
    from pathlib import Path

    from runout.pointmass.sweep import load_sweep, run_sweep

    from runout.io.outdir import check_writable

    plan = load_sweep(args.sweep)
    out = check_writable(Path(args.out) if args.out else Path(plan.values.output.directory))
    client, cluster = _client(args)
    try:
        summary = run_sweep(plan, out, client=client, progress=True)
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    for key in ("members", "member_steps", "kernel_time_s", "member_steps_per_s", "runout_length_m",
                "end_reasons"):
        value = summary[key]
        print(f"{key:>20}: {value:.6g}" if isinstance(value, float) else f"{key:>20}: {value}")
    print(f"{'products':>20}: {out}/")
    return 0
