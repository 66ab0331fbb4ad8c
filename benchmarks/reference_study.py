"""Benchmark: the whole reference study as a campaign, with one and with two workers.

Runs ``examples/reference_study.toml`` (calibration on case 1, the four cases with the
lattice at 2 mm and 10 meshes, and the Mazars counterpart) twice in the same run, on a
local cluster of one worker and then of two, each into a fresh directory, and prints
the wall times, the parallel efficiency ``T1 / (2 T2)`` and whether the two runs gave
the same bits (they must). Target for the full study on the 2-core machine: under
15 minutes with two workers. Measured on that machine: 1 worker 1,466 s, 2 workers
881 s (speed-up 1.66, efficiency 83 %, the same bits); before the shared shrinkage
stages and the ordered priorities, 1,804 s and 1,054 s.

    python benchmarks/reference_study.py            # the full study (39 min: 24 + 15)
    python benchmarks/reference_study.py --quick    # 4 mm cells, 3 meshes, 28 days
"""

from __future__ import annotations

import argparse
import logging
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: see beamparticle.cli

from beamparticle.campaigns.resolve import load_campaign  # noqa: E402
from beamparticle.campaigns.runner import ClusterOptions, run_campaign  # noqa: E402

CAMPAIGN = Path(__file__).resolve().parents[1] / "examples" / "reference_study.toml"
COMPARED = ("cases.csv", "mean_curves.csv", "summary.json", "calibration.csv")


def timed_run(campaign, out: Path, workers: int):
    started = time.perf_counter()
    outcome = run_campaign(campaign, out, cluster=ClusterOptions(workers=workers))
    return outcome, time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="the quick version")
    arguments = parser.parse_args()
    import distributed  # noqa: F401  (configures its loggers: quieten them after)

    logging.getLogger("distributed").setLevel(logging.ERROR)
    campaign = load_campaign(CAMPAIGN, quick=arguments.quick)
    runs = sum(m.realizations for m in campaign.models) * len(campaign.cases)
    print(f"reference study ({'quick' if arguments.quick else 'full'}): {runs} case runs")
    with tempfile.TemporaryDirectory(prefix="reference-study-") as folder:
        times, outputs = {}, {}
        for workers in (1, 2):
            out = Path(folder) / f"workers-{workers}"
            outcome, times[workers] = timed_run(campaign, out, workers)
            outputs[workers] = {name: (out / name).read_bytes() for name in COMPARED}
            print(
                f"  {workers} worker(s): {times[workers]:8.1f} s wall, "
                f"{outcome.computed} realizations computed, {len(outcome.failures)} failed"
            )
    efficiency = times[1] / (2 * times[2])
    print(f"  speed-up 1 -> 2 workers: {times[1] / times[2]:.2f}, efficiency {efficiency:.0%}")
    same = outputs[1] == outputs[2]
    print(f"  same bits with 1 and 2 workers: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
