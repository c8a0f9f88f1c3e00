"""``python -m dynatrack bench …``: ``dynatrack bench`` with its runs as tasks on a Dask cluster.

    python -m dynatrack bench SEQUENCES… --train FILES… [--methods M] [--seeds N] [--particles P]
        --out DIR [--json] [--scheduler ADDRESS | --local N]

The options are ``dynatrack bench``'s, and the folder written is the same (``results.json``,
``results.md``, ``errors.svg``, ``results.html``). ``--scheduler``: the address of a running
Dask scheduler (``tcp://host:8786``, e.g. one that dask-jobqueue's SLURMCluster started, or
``dask scheduler``); ``--local N``: a LocalCluster of N single-threaded workers on this machine
(the default, with one worker per core). Failed runs are listed on stderr and the exit status
is 1; the results of the others are written.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from . import DynatrackError, bench


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m dynatrack", description="dynatrack's benchmark on a Dask cluster")
    commands = parser.add_subparsers(dest="command", required=True)
    b = commands.add_parser("bench", help="every method on every sequence over seeds, one Dask task per run")
    b.add_argument("sequences", nargs="+")
    b.add_argument("--train", nargs="+", required=True)
    b.add_argument("--methods", default="physics,pf-smooth,pf-mocap,apf5-smooth,apf5-mocap")
    b.add_argument("--seeds", type=int, default=3)
    b.add_argument("--particles", type=int)
    b.add_argument("--out", required=True)
    b.add_argument("--json", action="store_true")
    where = b.add_mutually_exclusive_group()
    where.add_argument("--scheduler", help="address of a running Dask scheduler")
    where.add_argument("--local", type=int, metavar="N", help="a LocalCluster of N single-threaded workers [default: one per core]")
    args = parser.parse_args(argv)

    from distributed import Client, LocalCluster

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.local or os.cpu_count() or 1, threads_per_worker=1)
        client = Client(cluster)
    try:
        result = bench(args.sequences, args.train, args.methods, args.seeds, args.particles, client=client, out=args.out, progress=not args.json)
    except DynatrackError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    for failure in result["failures"]:
        print(f"error: {failure['method']} on {failure['sequence']}, seed {failure['seed']}: {failure['error']}", file=sys.stderr)
    if args.json:
        print(json.dumps({"methods": result["methods"]}))
    else:
        with open(os.path.join(args.out, "results.md"), encoding="utf-8") as table:
            print(table.read(), end="")
        print(f"wrote {args.out}")
    return 1 if result["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
