"""Speed of the event-driven fracture solver on the reference three-point bending test.

Usage: python benchmarks/bending.py [--quick] [--backend auto|cholmod|superlu] [--seed N]
       [--notched] [--teeth N [--fracture-energy G_F]] [--max-displacement M]

Runs the default unnotched beam (840 x 100 x 100 mm, 800 mm span, 2 mm cells: about
21,000 cells; ``--notched``: the RILEM notch, 50 x 2 mm, cut at rest, the test under
crack-opening control) until the force falls below 10 % of its peak, with brittle
beams (``--teeth N``: the saw-tooth law with N teeth and ``G_F``, default 100 N/m;
each tooth is an event), and prints the wall time,
the number of events, the time per event, and two ratios measured in the same run (the
machine is shared, so absolute times vary):

* time per event (the event loop; the set-up, assembly and first factorisation, is
  printed apart) / time of one solve with the same factorisation (target: within 3).
  The solve is the median one-column solve of the run itself, timed inside the run
  with the run's factor; a solve repeated in a tight loop (cache-hot, usually faster
  on this shared machine) is printed too;
* time per event / a refactorise-every-event baseline (assemble, factorise and solve
  three right-hand sides, the work a plain solver does per event), timed on every 40th
  event of the run (the time it takes is left out of the run's) and on the final state.

It also splits the event loop into its linear algebra (solves, low-rank factor updates,
spring forces, each timed in the run) and the book-keeping around it.

Targets: whole curve under 60 s (stretch 20 s; with ``--teeth 10`` too), time per event
within 3 solves.
``--quick`` uses 4 mm cells (about 5,000 cells) for CI.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from beamparticle.geometry.specimen import BendingLayout, Specimen
from beamparticle.lattice.backends import SingularMatrixError, get_backend
from beamparticle.lattice.bending import (
    PLATES,
    LatticeBendingLoading,
    lattice_bending_setup,
    lattice_bending_stages,
)
from beamparticle.lattice.calibration import calibrate
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions, FractureSolver
from beamparticle.lattice.laws import BrittleLaw, SawtoothLaw
from beamparticle.lattice.model import build_lattice


def _best(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return float(np.median(times))


def _time_solves(backend) -> tuple[list, list]:
    """Wrap the factorisations of `backend` to log (columns, seconds) of every solve and
    the seconds of every low-rank modification."""
    log, modifications = [], []
    factorize = backend.factorize

    def timed_factorize(matrix):
        factor = factorize(matrix)
        solve, modify = factor.solve, factor.modify

        def timed_solve(rhs):
            started = time.perf_counter()
            x = solve(rhs)
            log.append(
                (1 if np.ndim(rhs) == 1 else np.shape(rhs)[1], time.perf_counter() - started)
            )
            return x

        def timed_modify(*args, **kwargs):
            started = time.perf_counter()
            modify(*args, **kwargs)
            modifications.append(time.perf_counter() - started)

        factor.solve, factor.modify = timed_solve, timed_modify
        return factor

    backend.factorize = timed_factorize
    return log, modifications


def _time_forces(network) -> list:
    """Wrap the spring forces of `network` (``B u`` and the contacts') to log their seconds."""
    log = []
    forces = network.forces

    def timed_forces(*args, **kwargs):
        started = time.perf_counter()
        result = forces(*args, **kwargs)
        log.append(time.perf_counter() - started)
        return result

    network.forces = timed_forces
    return log


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="4 mm cells")
    parser.add_argument("--backend", default="auto")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--notched", action="store_true", help="the 50 mm RILEM notch")
    parser.add_argument("--teeth", type=int, default=None, help="saw-tooth law, N teeth")
    parser.add_argument("--fracture-energy", type=float, default=100.0, help="G_F (N/m)")
    parser.add_argument(
        "--max-displacement",
        type=float,
        default=6e-4,
        help="end of the test (m) if the "
        "force has not fallen below 10 %% of its peak (a tough beam's tail is long)",
    )
    args = parser.parse_args()
    cell_size = 0.004 if args.quick else 0.002
    specimen = Specimen()  # the lattice of the rectangle; the notch is cut at rest
    tested = Specimen(notch_depth=0.05, notch_width=0.002) if args.notched else specimen
    failure_law = (
        BrittleLaw() if args.teeth is None else SawtoothLaw(args.fracture_energy, args.teeth)
    )
    props = calibrate(34e9, 0.2)
    started = time.perf_counter()
    lattice = build_lattice(
        specimen,
        cell_size,
        rng=np.random.default_rng(args.seed),
        beam_modulus=props.beam_modulus,
        inertia_factor=props.inertia_factor,
    )
    build_time = time.perf_counter() - started
    setup = lattice_bending_setup(lattice, tested, BendingLayout())
    stages = lattice_bending_stages(
        setup,
        LatticeBendingLoading(max_displacement=args.max_displacement, stop_force_fraction=0.1),
        shrinkage=False,
    )
    backend = get_backend(args.backend)
    plain_factorize = backend.factorize
    solve_log, modify_log = _time_solves(backend)
    free = np.setdiff1d(np.arange(setup.n_dofs), stages[-1].prescribed)
    rhs = np.random.default_rng(0).normal(size=(len(free), 3))

    def refactorise_and_solve(network):
        """What a plain solver does per event: assemble, factorise, solve."""
        plain_factorize(network.assemble()[free][:, free]).solve(rhs)

    samples, sampling = [], []

    def sample(event, u, intact):
        # the refactorise-every-event baseline, on a sample of the run's own events
        if event.stage == stages[-1].name and len(solver.events) % 40 == 0:
            began = time.perf_counter()
            refactorise_and_solve(solver.network)
            samples.append(time.perf_counter() - began)
            sampling.append(samples[-1])

    solver = FractureSolver(
        lattice,
        FailureCriterion(1.2e-4, 2e-3),
        ContactLaw(0.3),
        extra_bodies=PLATES,
        foundation=setup.hinges(),
        failure_law=failure_law,
        options=FractureOptions(backend=backend),
        observer=sample,
    )
    force_log = _time_forces(solver.network)
    setup_times = []
    start_stage = solver._start_stage

    def timed_start(stage):
        began = time.perf_counter()
        state = start_stage(stage)
        setup_times.append(time.perf_counter() - began)
        return state

    solver._start_stage = timed_start
    started = time.perf_counter()
    result = solver.run(stages)
    run_time = time.perf_counter() - started - sum(sampling)  # without the baseline samples
    solve_log = list(solve_log)  # the solves of the run, not of the baselines below
    force_log, modify_log = list(force_log), list(modify_log)
    events = len(result.force)
    setup_time = sum(setup_times)
    per_event = (run_time - setup_time) / events  # the event loop

    # baselines on the final state too, same backend, in the same run (when the test
    # ended with a beam broken through, the final state is a mechanism: samples only)
    solve_time = float("nan")
    with threadpool_limits(1, user_api="blas"):
        try:
            factor = plain_factorize(solver.network.assemble()[free][:, free])
        except SingularMatrixError:
            print("the final state is a mechanism: the baselines are the run's samples")
        else:
            solve_time = _best(lambda: factor.solve(rhs[:, 0]), 10)
            for _ in range(2):
                began = time.perf_counter()
                refactorise_and_solve(solver.network)
                samples.append(time.perf_counter() - began)
        refactor_time = float(np.median(samples))

    peak = int(np.argmax(result.force))
    law = "brittle" if args.teeth is None else f"saw-tooth, {args.teeth} teeth"
    beam = "notched" if args.notched else "unnotched"
    print(f"{beam} beam, {law} beams")
    print(
        f"backend {backend.name}; {lattice.n_cells} cells, {lattice.n_beams} beams, "
        f"{setup.n_dofs} DOF; lattice built in {build_time:.2f} s"
    )
    print(
        f"peak {result.force[peak]:.1f} N at {result.displacement[peak] * 1e3:.4f} mm; "
        f"{len(result.broken_order)} broken beams; stop: {result.stop_reason}"
    )
    print(
        f"events {events}, solver wall time {run_time:.2f} s (set-up: assembly and first "
        f"factorisation {setup_time:.2f} s), solves {result.n_solves} "
        f"({result.n_solves / events:.2f} per event)"
    )
    print(
        f"time per event {per_event * 1e3:.1f} ms in the event loop "
        f"({run_time / events * 1e3:.1f} ms with the set-up)"
    )
    in_run = [seconds for columns, seconds in solve_log if columns == 1]
    if in_run:
        typical = float(np.median(in_run))
        solving = sum(seconds for _, seconds in solve_log) / events
        print(
            f"one solve with the run's factor, timed in the run: {typical * 1e3:.1f} ms "
            f"(median of {len(in_run)} one-column solves); time per event = "
            f"{per_event / typical:.2f} solves (target <= 3), {run_time / events / typical:.2f} "
            f"with the set-up; solving is {solving / per_event:.0%} of the event loop"
        )
        algebra = solving + (sum(modify_log) + sum(force_log)) / events
        print(
            f"solves, factor updates and spring forces take {algebra / typical:.2f} solves "
            f"per event ({algebra * 1e3:.1f} ms); the rest, {(per_event - algebra) * 1e3:.1f} "
            "ms, is book-keeping"
        )
    if np.isfinite(solve_time):
        print(
            f"one solve in a tight loop (fresh factor of the final matrix, cache-hot) "
            f"{solve_time * 1e3:.1f} ms: time per event = {per_event / solve_time:.2f} of them"
        )
    print(
        f"refactorise-every-event baseline {refactor_time * 1e3:.0f} ms per event (median of "
        f"{len(samples)}: every 40th event of the run and the final state): "
        f"speed-up x{refactor_time / per_event:.1f}"
    )
    print(f"energy balance error {result.energy_balance_error:.2e}")
    total = build_time + run_time
    print(
        f"whole curve {total:.1f} s (target < 60 s, stretch < 20 s): "
        f"{'OK' if total < 60 else 'MISSED'}"
    )


if __name__ == "__main__":
    main()
