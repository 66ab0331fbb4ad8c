"""Speed of a surface cracking run: one 150 x 150 mm patch, 1 mm cells, a year of drying.

Usage: python benchmarks/surface_cracking.py [--analyze all|final] [--shrinkage-coefficient K]
[--seed N] [--quick]

Runs ``examples/surface_cracking.toml`` (bonded 5 mm skin, FE drying through the
depth for one year; about 22,000 cells) into a temporary run directory, with the
rendering at 50 µm and the image analysis of ``analyze-image``, and prints the
events, breaks, time per break and the wall time of each part (drying, lattice,
fracture, output times, image analysis). ``--shrinkage-coefficient`` replaces the
drying's ``k_sh``: by default 4e-3, which cracks the skin into a network (the
example's 1e-3 cracks it lightly: ``--shrinkage-coefficient 1e-3``). The target is
under 60 s in all on a 2-core machine; the machine may be shared: absolute times vary.
``--quick``: the study's quick version.

It then prints the floor of a break on the same system, measured in the same run: one
rank-3 update of the factor of the intact skin (its three beam modes) and one solve
with it, the least an exact event-driven solver does per break, times the breaks.

Measured once (2-core machine, possibly shared; default arguments): 22,500 cells,
66,877 beams, 15,960 events, 12,893 breaks, fracture 523 s (40.6 ms per break),
drying 4.2 s, lattice 1.1 s, output times 5.4 s, image analysis 9.4 s: 543 s in all,
nine times the target; the breaks dominate. Again on 2026-12-24: fracture 625 s (48.5
ms per break, 1.41 solves per break), 646 s in all; the floor 17.7 ms per break (a
solve 12.9 ms, a rank-3 update 4.8 ms, medians of 20), 228 s for the 12,893 breaks:
the target is out of reach of one exact break per event on this system (with `k_sh` =
1e-3: 1,534 breaks, 67 s).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.sparse as sp  # noqa: E402

from beamparticle.geometry.specimen import Specimen  # noqa: E402
from beamparticle.lattice.backends import get_backend  # noqa: E402
from beamparticle.lattice.skin import skin_foundation  # noqa: E402
from beamparticle.lattice.springs import SpringNetwork  # noqa: E402
from beamparticle.studies.common import contact_law_from_config, lattice_for_study  # noqa: E402
from beamparticle.studies.surface import skin_restraint  # noqa: E402
from beamparticle.study import load_study, run_study  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "surface_cracking.toml"


def floor_per_break(config, repeat: int = 20) -> tuple[float, float]:
    """(solve, update) seconds: one solve with the factor of the intact skin of `config`
    and one rank-3 downdate of it by a beam's three modes (medians of `repeat`)."""
    surface = config.surface
    lattice, _ = lattice_for_study(
        Specimen(surface.width, surface.height, surface.skin_depth),
        config.lattice,
        config.material,
        rng=np.random.default_rng(config.seed),
    )
    restraint, _ = skin_restraint(config)
    foundation = skin_foundation(lattice, restraint.stiffness) if restraint.bonded else None
    network = SpringNetwork(
        lattice, contact_law_from_config(config.contact), lattice.n_dofs, foundation=foundation
    )
    factor = get_backend(config.solver.backend).factorize(sp.csc_matrix(network.assemble()))
    rhs = np.random.default_rng(0).normal(size=lattice.n_dofs)
    solves, updates = [], []
    for beam in np.random.default_rng(1).choice(lattice.n_beams, repeat, replace=False):
        started = time.perf_counter()
        factor.solve(rhs)
        solves.append(time.perf_counter() - started)
        modes = slice(3 * beam, 3 * beam + 3)
        columns = sp.diags(np.sqrt(network.beam_stiffness[modes])) @ network.beam_operator[modes]
        started = time.perf_counter()
        factor.modify(sp.csc_matrix(columns.T), -1.0)
        updates.append(time.perf_counter() - started)
    return float(np.median(solves)), float(np.median(updates))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--analyze", choices=("all", "final"), default="final")
    parser.add_argument("--shrinkage-coefficient", type=float, default=4e-3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    config = load_study(EXAMPLE, overrides={"seed": args.seed})
    drying = {} if args.shrinkage_coefficient is None else {
        "shrinkage_coefficient": args.shrinkage_coefficient
    }  # fmt: skip
    config = config.model_copy(
        update={
            "output": config.output.model_copy(update={"analyze": args.analyze}),
            "drying": config.drying.model_copy(update=drying),
        }
    )
    with tempfile.TemporaryDirectory() as directory:
        started = time.perf_counter()
        outcome = run_study(config, Path(directory) / "run", quick=args.quick)
        wall = time.perf_counter() - started
    results = outcome.summary["results"]
    breaks = results["n_broken_beams"]
    fracture = results["timings_s"]["fracture"]
    print(f"cells {results['n_cells']}, beams {results['n_beams']}")
    print(f"events {results['n_events']}, breaks {breaks}, solves {results['n_solves']}")
    print(
        f"fracture {fracture:.2f} s, time per break "
        + (f"{1e3 * fracture / breaks:.2f} ms" if breaks else "n/a (no break)")
    )
    if breaks and results["n_solves"]:
        # what a break costs in solves (the figure that does not depend on the machine)
        print(
            f"solves per break {results['n_solves'] / breaks:.2f}, "
            f"fracture time per solve {1e3 * fracture / results['n_solves']:.2f} ms"
        )
    for part, seconds in results["timings_s"].items():
        print(f"  {part}: {seconds:.2f} s")
    print(f"closed cells {results['n_regions']}, weibull_shape {results['weibull_shape']}")
    print(f"energy balance error {results['energy_balance_error']:.2e}")
    print(f"total {wall:.1f} s (target < 60 s)")
    solve, update = floor_per_break(config)
    print(
        f"floor of a break on this system: one solve {1e3 * solve:.2f} ms + one rank-3 "
        f"update {1e3 * update:.2f} ms = {1e3 * (solve + update):.2f} ms; "
        f"x {breaks} breaks = {breaks * (solve + update):.1f} s"
    )


if __name__ == "__main__":
    main()
