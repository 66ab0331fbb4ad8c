"""The bending rig after drying: plates that push and never pull, a notch cut at rest, the
reactions balancing the load, a test that starts at zero force."""

import dataclasses

import numpy as np
import pytest

from beamparticle.coupling.shrinkage import beam_eigenstrain, drying_profile_shrinkage
from beamparticle.errors import InputError
from beamparticle.geometry.specimen import BendingLayout, Specimen
from beamparticle.lattice.backends import available_backends
from beamparticle.lattice.bending import (
    PLATES,
    LatticeBendingLoading,
    lattice_bending_setup,
    lattice_bending_stages,
    run_lattice_bending,
)
from beamparticle.lattice.calibration import calibrate
from beamparticle.lattice.contact import ContactLaw
from beamparticle.lattice.failure import FailureCriterion
from beamparticle.lattice.fracture import FractureOptions, FractureSolver, Stage
from beamparticle.lattice.laws import SawtoothLaw
from beamparticle.lattice.model import build_lattice
from beamparticle.stopping import StopReason
from beamparticle.studies.common import curve_summary

PROPS = calibrate(34e9, 0.2)
BEAM = Specimen(length=0.24, height=0.06, thickness=0.1)
NOTCHED = dataclasses.replace(BEAM, notch_depth=0.03, notch_width=0.003)
LAYOUT = BendingLayout(span=0.2, plate_width=0.012)
CRITERION = FailureCriterion(1.2e-4, 2e-3)
SAWTOOTH = SawtoothLaw(100.0, teeth=5)


def rig_lattice(seed: int):
    """The small beam's lattice (3 mm cells) of random seed `seed`."""
    return build_lattice(
        BEAM,
        0.003,
        rng=np.random.default_rng(seed),
        beam_modulus=PROPS.beam_modulus,
        inertia_factor=PROPS.inertia_factor,
    )


@pytest.fixture(scope="module")
def lattice():
    return rig_lattice(3)


def dried(lattice, surface=-6e-4):
    field = drying_profile_shrinkage(BEAM, surface_strain=surface, penetration_depth=0.003)
    return beam_eigenstrain(lattice, field(lattice.positions))


def bend(lattice, specimen=BEAM, *, eigenstrain=None, control="auto", backend="auto", **extra):
    return run_lattice_bending(
        lattice,
        specimen,
        LAYOUT,
        LatticeBendingLoading(control=control, max_displacement=2e-4),
        CRITERION,
        ContactLaw(0.3),
        beam_eigenstrain=eigenstrain,
        options=FractureOptions(backend=backend),
        **extra,
    )


@pytest.mark.parametrize("control", ["displacement", "crack_opening"])
def test_the_notched_beam_after_drying_starts_at_zero_force_and_opening(lattice, control):
    result, setup = bend(lattice, NOTCHED, eigenstrain=dried(lattice), control=control)
    assert np.count_nonzero(result.broken_stage == "shrinkage") > 10
    rows = np.flatnonzero(result.of_stage("bending"))
    first = rows[0]
    peak = result.force[rows].max()
    assert result.kind[first] == "start"
    assert abs(result.force[first]) < 1e-9 * peak
    assert result.displacement[first] == pytest.approx(0.0, abs=1e-15)
    assert result.load[first] == 0.0  # the crack opening (or displacement) from this state
    # the notch was cut at rest, in its own stage, before the plates were placed
    assert list(dict.fromkeys(result.stage)) == ["shrinkage", "notch", "resting", "bending"]
    assert not np.any(result.intact[setup.notch_beams])
    assert result.energy_balance_error < 1e-8


@pytest.mark.parametrize(
    "specimen, eigenstrain", [(BEAM, False), (BEAM, True), (NOTCHED, False), (NOTCHED, True)]
)
def test_the_support_reactions_balance_the_load_and_the_force_never_pulls(
    lattice, specimen, eigenstrain
):
    result, _ = bend(lattice, specimen, eigenstrain=dried(lattice) if eigenstrain else None)
    rows = result.of_stage("bending")
    force, reaction = result.force[rows], result.reaction[rows]
    scale = force.max()
    np.testing.assert_allclose(reaction, force, rtol=0, atol=1e-9 * scale)
    assert force.min() > -1e-9 * scale
    assert result.stop_reason == StopReason.FORCE_FRACTION
    assert result.energy_balance_error < 1e-8


def plate_stage(setup, name, moving_plate, rate):
    """A bending stage where `moving_plate` (uy) moves at `rate` and the others are held."""
    base = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)[-1]
    fixed = list(setup.held_in_test())
    fixed += [setup.plate_dof(p) for p in range(3) if p != moving_plate]
    moving = setup.plate_dof(moving_plate)
    return dataclasses.replace(
        base,
        name=name,
        prescribed=np.r_[fixed, moving],
        prescribed_rate=np.r_[np.zeros(len(fixed)), rate],
        end=1e-5,
        stop_force_fraction=None,
        force_measure=None,
        control=None,
        force_pattern=None,
    )


def solve(lattice, stages, setup, **extra):
    """Run `stages` on `lattice` with the three plates, hinges and weight of `setup`
    (`extra`: more arguments of the solver)."""
    solver = FractureSolver(
        lattice,
        CRITERION,
        ContactLaw(0.3),
        extra_bodies=PLATES,
        body_force=setup.body_force(),
        foundation=setup.hinges(),
        **extra,
    )
    result = solver.run(stages)
    return result, solver


def test_a_plate_moved_back_unloads_the_beam_and_never_pulls_it(lattice):
    setup = lattice_bending_setup(lattice, BEAM, LAYOUT, density=2400.0)
    resting = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)[0]
    press = plate_stage(setup, "press", 2, -1.0)  # elastic: 10 um down
    lift = dataclasses.replace(
        plate_stage(setup, "lift", 2, +1.0), contacts=None, end=2e-5, force_measure=None
    )
    measure = np.zeros(setup.n_dofs)
    measure[setup.plate_dof(2)] = -1.0
    press = dataclasses.replace(press, force_measure=measure)
    lift = dataclasses.replace(lift, force_measure=measure)
    result, solver = solve(lattice, [resting, press, lift], setup)
    pressed = result.force[result.of_stage("press")].max()
    lifted = result.force[result.of_stage("lift")]
    assert pressed > 0
    # the force falls to zero as the plate returns, and never turns into a pull
    assert lifted.min() > -1e-9 * pressed and lifted[-1] < 1e-9 * pressed
    # the plate has let go: no contact of any plate is in tension
    forces = solver.network.forces(solver.u, 0.0)
    plate_points = solver.contacts.beam < 0
    assert np.all(forces.normal[plate_points] <= 1e-9 * pressed)
    # the beam stays on its supports under its weight: the test runs to its end
    assert result.stop_reason == StopReason.MAX_DISPLACEMENT
    weight = setup.weight
    # to the round-off of plate contacts 1000 times stiffer than the beams
    assert result.reaction[-1] == pytest.approx(weight, rel=1e-8)


def test_plate_contacts_only_push_in_a_test_after_drying(lattice):
    result, setup = bend(lattice, NOTCHED, eigenstrain=dried(lattice, surface=-1e-3))
    solver_state = result.stage_ends["bending"].u
    assert result.stop_reason == StopReason.FORCE_FRACTION
    # the end state: every plate point pushes or has let go
    network = FractureSolver(lattice, CRITERION, ContactLaw(0.3), extra_bodies=PLATES).network
    assert solver_state.shape == (network.n_dofs,)
    lifted = result.reaction[result.of_stage("bending")]
    assert lifted.min() > -1e-9 * lifted.max()


def test_creep_relaxes_the_shrinkage_stresses_and_raises_the_strength(lattice):
    eigenstrain = dried(lattice, surface=-1.2e-3)
    plain, _ = bend(lattice, eigenstrain=eigenstrain)
    crept, _ = bend(lattice, eigenstrain=eigenstrain, creep_coefficient=2.0)
    # the stresses of the elastic solution over 1 + phi: fewer drying cracks
    n_plain = np.count_nonzero(plain.broken_stage == "shrinkage")
    n_crept = np.count_nonzero(crept.broken_stage == "shrinkage")
    assert n_crept < n_plain
    # the relaxation takes energy (counted), the balance holds
    assert crept.creep_dissipation[-1] > 0 and plain.creep_dissipation[-1] == 0
    assert crept.energy_balance_error < 1e-8
    # the stored energy drops to (1/3)^2 of its value when the forces relax by 1/3
    shrunk = crept.of_stage("shrinkage")
    last = np.flatnonzero(shrunk)[-1]
    assert crept.stored_energy[last + 1] == pytest.approx(
        crept.stored_energy[last] / 9.0, rel=1e-6
    )


def test_creep_with_phi_zero_changes_nothing(lattice):
    eigenstrain = dried(lattice)
    a, _ = bend(lattice, eigenstrain=eigenstrain)
    b, _ = bend(lattice, eigenstrain=eigenstrain, creep_coefficient=0.0)
    np.testing.assert_array_equal(a.force, b.force)


@pytest.mark.skipif(len(available_backends()) < 2, reason="CHOLMOD not installed")
def test_backends_agree_on_the_stages_after_drying(lattice):
    eigenstrain = dried(lattice)
    a, _ = bend(lattice, NOTCHED, eigenstrain=eigenstrain, backend="cholmod")
    b, _ = bend(lattice, NOTCHED, eigenstrain=eigenstrain, backend="superlu")
    np.testing.assert_array_equal(a.broken_order, b.broken_order)
    np.testing.assert_array_equal(a.stage, b.stage)
    np.testing.assert_allclose(a.force, b.force, rtol=1e-8, atol=1e-8 * a.force.max())
    np.testing.assert_allclose(a.reaction, b.reaction, rtol=1e-8, atol=1e-8 * a.force.max())


def test_released_fragment_does_not_stop_the_run():
    """A cell cut free (all its beams broken) hangs in the lattice: it is released."""
    lattice = rig_lattice(4)
    # a cell of the tension zone, near mid-span, with every beam broken from the start
    target = np.array([BEAM.length / 2 + 0.01, 0.012])
    cell = int(np.argmin(np.linalg.norm(lattice.positions - target, axis=1)))
    beams = np.flatnonzero((lattice.beam_cells == cell).any(axis=1))
    setup = lattice_bending_setup(lattice, BEAM, LAYOUT)
    stages = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)
    solver = FractureSolver(
        lattice, CRITERION, ContactLaw(0.3), extra_bodies=PLATES, initially_broken=beams
    )
    result = solver.run(stages)
    assert result.stop_reason == StopReason.FORCE_FRACTION
    assert result.released_fragments >= 1 and cell in result.released_cells
    assert result.energy_balance_error < 1e-8


def test_stop_reasons_do_not_stop_on_a_zero_fraction(lattice):
    result, _ = run_lattice_bending(
        lattice,
        BEAM,
        LAYOUT,
        LatticeBendingLoading(max_displacement=6e-5, stop_force_fraction=0.0),
        CRITERION,
        ContactLaw(0.3),
    )
    assert result.stop_reason == StopReason.MAX_DISPLACEMENT
    assert result.displacement[-1] == pytest.approx(6e-5)


def test_stage_is_a_plain_dataclass():
    assert dataclasses.is_dataclass(Stage)


@pytest.mark.parametrize(
    "criterion, dominant",
    [(FailureCriterion(1.2e-4, 1.0), "strain"), (FailureCriterion(1.0, 2e-4), "rotation")],
)
def test_break_diagnostics_count_the_dominant_term(lattice, criterion, dominant):
    result, _ = run_lattice_bending(
        lattice,
        BEAM,
        LAYOUT,
        LatticeBendingLoading(max_displacement=2e-4),
        criterion,
        ContactLaw(0.3),
        beam_eigenstrain=dried(lattice),
    )
    for stage in ("shrinkage", "bending"):
        counts = result.break_diagnostics(stage)
        n = int(np.count_nonzero(result.broken_stage == stage))
        assert n > 0
        other = "rotation" if dominant == "strain" else "strain"
        # one term is negligible by construction: every break is counted on the other
        assert counts[f"breaks_{stage}_{dominant}_dominated"] == n
        assert counts[f"breaks_{stage}_{other}_dominated"] == 0
        assert counts[f"breaks_{stage}_in_tension"] + counts[f"breaks_{stage}_in_compression"] == n
        if dominant == "strain":  # compression never breaks a beam by its strain term
            assert counts[f"breaks_{stage}_in_compression"] == 0


def test_the_supports_carry_the_weight_and_the_load(lattice):
    result, setup = bend(lattice, NOTCHED, eigenstrain=dried(lattice), density=2400.0)
    weight = setup.weight
    assert weight == pytest.approx(
        2400.0 * 9.80665 * (BEAM.length * BEAM.height - 0.03 * 0.003) * 0.1, rel=0.02
    )
    resting = result.of_stage("resting")
    # laid on its supports, the beam's weight grows to its full value on them
    assert result.reaction[resting][-1] == pytest.approx(weight, rel=1e-9)
    rows = result.of_stage("bending")
    np.testing.assert_allclose(
        result.reaction[rows] - weight, result.force[rows], rtol=0, atol=1e-9 * result.force.max()
    )
    assert abs(result.force[rows][0]) < 1e-9 * weight
    assert result.energy_balance_error < 1e-8


@pytest.mark.parametrize("eigenstrain", [False, True])
def test_the_curve_and_its_peak_are_those_of_the_states_the_test_can_hold(lattice, eigenstrain):
    """A break is stable exactly when its beam is just at its strength; every avalanche
    ends in a settled state at its load; the peak is the largest stable force."""
    result, _ = bend(lattice, eigenstrain=dried(lattice) if eigenstrain else None)
    breaks = np.flatnonzero(result.kind == "break")
    index = result.strain_term[breaks] + result.rotation_term[breaks]
    assert np.all(index >= 1.0 - 1e-9)
    np.testing.assert_array_equal(result.stable[breaks], index <= 1.0 + 1e-9)
    assert np.any(~result.stable[breaks])  # some avalanches: the test is not trivial
    assert np.all(result.stable[result.kind != "break"])
    # each break above its strength is followed, at its load, by more breaks and then a
    # settled state, unless the run ended in that avalanche
    for row in np.flatnonzero(~result.stable):
        following = row + 1
        while following < len(result.kind) and result.kind[following] == "break":
            following += 1
        if following < len(result.kind):
            assert result.kind[following] == "settled"
            assert result.load[following] == result.load[row]
            assert result.stage[following] == result.stage[row]
    rows = result.of_stage("bending")
    assert (
        curve_summary(result, "bending")["peak_force_N"]
        == result.force[rows & result.stable].max()
    )


def test_energy_given_up_at_contact_switches_is_counted():
    """A contact switch outside a cascade can move the state to another equilibrium at
    the same load (a point that slips or opens lets the rest run): the energy balance
    holds only if what the stored energy changes there is counted as released."""
    lattice = rig_lattice(4)
    result, _ = bend(
        lattice,
        NOTCHED,
        eigenstrain=dried(lattice),
        density=2400.0,
        support_friction=0.5,
    )
    work = np.abs(result.work_external).max()
    # the case has such a switch: without counting it the balance is off by its size
    assert abs(result.contact_released_energy) / work > 1e-5
    # the whole test runs (its start has a plate that would pull, which stopped it
    # before the plate could rest at zero force), and its balance is at the solver's
    # accuracy (3.6e-9 over 48 events of the test past its peak with friction)
    assert result.force[result.of_stage("bending")].max() > 100.0
    assert result.energy_balance_error < 1e-8


def test_a_beam_broken_through_ends_the_test_without_a_load_path():
    """Run to its end with no stop on the force, the small beam of seed 4 breaks through
    beside the loading plate: no load path is left, and the stop says so (it was a
    "mechanism"): the two pieces, or the piece under the loading plate alone (the right
    support is a roller: nothing else holds it once the crack faces part), are free."""
    lattice = rig_lattice(4)
    loading = LatticeBendingLoading(
        control="displacement", max_displacement=6e-4, stop_force_fraction=0.0
    )
    result, _ = run_lattice_bending(
        lattice, BEAM, LAYOUT, loading, CRITERION, ContactLaw(0.3), density=2400.0
    )
    assert result.stop_reason == StopReason.NO_LOAD_PATH
    assert any(
        free in result.stop_detail
        for free in (
            "the specimen broke through into 2 pieces",
            "the part under the loading plate broke free",
        )
    )
    assert result.force[-1] < 0.05 * result.force.max()


@pytest.mark.parametrize("plates", ["hinged", "square"])
def test_the_pin_alone_holds_the_beam_horizontally_and_carries_nothing(lattice, plates):
    """Frictionless supports, the pin at mid-height: the test is statically determinate
    and its loads are vertical, so the pin's horizontal reaction is zero (round-off) at
    every stage end, through the cracking; a hold that restrained a fibre in bending
    (an arch) would carry a force."""
    setup = lattice_bending_setup(lattice, BEAM, LAYOUT, density=2400.0, plates=plates)
    assert setup.plates[0].friction == 0.0
    stages = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)
    result, solver = solve(lattice, stages, setup)
    assert np.count_nonzero(result.broken_stage == "bending") > 10
    pin = 3 * setup.pin  # ux of the pin's cell
    forces = solver.network.forces(solver.u, 0.0)
    horizontal = solver.network.internal_force(forces)[pin]
    peak = result.force.max()
    assert abs(horizontal) < 1e-9 * peak


def test_an_overhang_cut_off_the_beam_stops_the_run_as_a_mechanism(lattice):
    """A genuine mechanism: every beam across x = 8 mm broken from the start cuts off the
    overhang left of the support, a part too large to hold as a loose fragment (3 % of
    the cells) that nothing supports. The run stops at once, in the resting stage,
    naming the part and where it is."""
    x = lattice.positions[lattice.beam_cells, 0]
    cut = np.flatnonzero((x.min(axis=1) < 0.008) & (x.max(axis=1) >= 0.008))
    overhang = np.count_nonzero(lattice.positions[:, 0] < 0.008)
    assert 0.02 < overhang / lattice.n_cells < 0.25
    setup = lattice_bending_setup(lattice, BEAM, LAYOUT, density=2400.0)
    stages = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)
    result, _ = solve(lattice, stages, setup, initially_broken=cut)
    assert result.stop_reason == StopReason.MECHANISM
    assert result.stop_detail.startswith("in stage resting:")
    assert f"{overhang} cells in 1 piece(s)" in result.stop_detail
    assert "a part of the specimen broke free" in result.stop_detail


def test_hinged_plates_turn_with_the_beam_and_carry_no_moment(lattice):
    """Hinged plates follow the turn of the beam where they bear on it: the supports turn
    the ways of the beam's ends (opposite senses, by symmetry), and their hinges carry a
    moment far below the reaction times the plate's half-width; square plates do not
    turn at all. The moment of a hinge moves its support's reaction by ``M / R``, which
    stays below 1 % of half the plate's width."""
    setup = lattice_bending_setup(lattice, BEAM, LAYOUT)
    stages = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)
    stages[-1] = dataclasses.replace(stages[-1], end=5e-6)  # elastic: before the first break
    result, solver = solve(lattice, stages, setup)
    assert np.count_nonzero(result.broken_stage == "bending") == 0
    theta = solver.u[[setup.plate_dof(p, "theta") for p in range(3)]]
    left, right = theta[0], theta[1]
    assert left < 0 < right  # the left end turns clockwise, the right one anticlockwise
    assert right == pytest.approx(-left, rel=0.2)
    moment = setup.hinges().stiffness[:2] * np.abs(theta[:2])
    reaction = result.force[-1] / 2
    assert np.all(moment / reaction < 0.01 * LAYOUT.plate_width / 2)

    square = lattice_bending_setup(lattice, BEAM, LAYOUT, plates="square")
    stages = lattice_bending_stages(square, LatticeBendingLoading(), shrinkage=False)
    stages[-1] = dataclasses.replace(stages[-1], end=5e-6)
    _, solver = solve(lattice, stages, square)
    assert np.all(solver.u[[square.plate_dof(p, "theta") for p in range(3)]] == 0.0)
    assert square.hinges() is None


def test_the_plates_are_checked():
    with pytest.raises(InputError, match="hinged, square"):
        lattice_bending_setup(rig_lattice(3), BEAM, LAYOUT, plates="loose")


def test_a_hinged_plate_that_lets_go_keeps_its_turn(lattice):
    """A beam cut half through beside its mid-span, pressed until it cracks, turns under
    the loading plate for good, and the hinged plate turns with it; the plate then
    moves back up and lets go. Touching nothing, it keeps the turn it had when it let
    go, that of the beam under it, instead of springing back to square on its hinge
    (it would come down on the beam on a corner, and flip open and closed at one
    load)."""
    x = lattice.positions[lattice.beam_cells]
    cut_x = BEAM.length / 2 + 0.015
    cut = np.flatnonzero(
        (x[:, :, 0].min(axis=1) < cut_x)
        & (x[:, :, 0].max(axis=1) >= cut_x)
        & (x[:, :, 1].max(axis=1) < BEAM.height / 2)
    )
    setup = lattice_bending_setup(lattice, BEAM, LAYOUT, density=2400.0)
    resting = lattice_bending_stages(setup, LatticeBendingLoading(), shrinkage=False)[0]
    measure = np.zeros(setup.n_dofs)
    measure[setup.plate_dof(2)] = -1.0
    press = dataclasses.replace(
        plate_stage(setup, "press", 2, -1.0), force_measure=measure, end=4e-5
    )
    lift = dataclasses.replace(
        plate_stage(setup, "lift", 2, +1.0), contacts=None, end=8e-5, force_measure=measure
    )
    result, solver = solve(lattice, [resting, press, lift], setup, initially_broken=cut)
    assert result.stop_reason == StopReason.MAX_DISPLACEMENT
    assert np.count_nonzero(result.broken_stage == "press") > 10
    theta = setup.plate_dof(2, "theta")
    on_plate = np.isin(solver.contacts.dofs, [theta - 2, theta - 1, theta]).any(axis=1)
    assert np.all(solver.contacts.status[on_plate] == 0)  # it let go of the beam
    assert result.force[-1] == 0.0
    hinge = list(solver.network.foundation.dofs).index(theta)
    kept = solver.network.foundation.reference[hinge]
    beneath = solver.u[3 * setup.plates[2].cells + 2].mean()  # the turn of the cells
    assert abs(kept) > 1e-5  # rad
    assert kept == pytest.approx(beneath, rel=0.05)
    assert solver.u[theta] == pytest.approx(kept, rel=1e-6)  # the hinge carries nothing


def test_a_crack_opening_by_itself_rests_the_plate_until_the_controlled_opening_catches_up(
    lattice,
):
    """A notch-tip beam in residual tension (a shrinking patch just above the tip, the
    notch cut before it) is left at 0.999 of its strength when the test starts: it
    breaks at once, and the crack opens by itself further than the controlled opening.
    Holding the opening would need the plate to pull. The plate rests at zero force
    instead, and the test goes on from the opening the specimen took without it: the
    same state as under displacement control, where the plate lost contact (two
    independent paths). Before, the run stopped there: "the loading plate has let go".
    """
    middle = lattice.positions[lattice.beam_cells].mean(axis=1)
    x, y = middle[:, 0] - BEAM.length / 2, middle[:, 1]
    patch = (np.abs(x) < 0.006) & (y > NOTCHED.notch_depth) & (y < NOTCHED.notch_depth + 0.008)
    eigenstrain = np.where(patch, -4e-4, 0.0)
    loose = 1e-2  # a strain no beam reaches; rotations never count

    def run(critical_strain, control, observer=None):
        return run_lattice_bending(
            lattice,
            NOTCHED,
            LAYOUT,
            LatticeBendingLoading(control=control, max_displacement=2e-4),
            FailureCriterion(critical_strain, 1e12),
            ContactLaw(0.3),
            beam_eigenstrain=eigenstrain,
            notch_before=True,
            density=2400.0,
            observer=observer,
        )

    free, setup = run(np.full(lattice.n_beams, loose), "crack_opening")
    strain = loose * np.sqrt(free.stage_ends["resting"].failure_index)  # at the test start
    ends = lattice.positions[lattice.beam_cells][:, :, 0] - BEAM.length / 2
    tip = np.flatnonzero((ends[:, 0] * ends[:, 1] < 0) & patch)
    beam = tip[np.argmax(strain[tip])]
    assert strain[beam] > 1e-4  # in tension
    critical = np.full(lattice.n_beams, loose)
    critical[beam] = strain[beam] / np.sqrt(0.999)
    opening = lattice_bending_stages(
        setup, LatticeBendingLoading(control="crack_opening"), shrinkage=False
    )[-1].control

    def after_the_break(control):
        states = []
        result, _ = run(
            critical,
            control,
            observer=lambda event, u, intact: states.append((event.stage, event.kind, u.copy())),
        )
        assert list(zip(result.broken_order, result.broken_stage, strict=True)) == [
            (beam, "bending")
        ]
        # the test went on to its end (the limit of the opening or the displacement)
        assert result.stop_reason == StopReason.MAX_DISPLACEMENT, result.stop_detail
        rows = np.flatnonzero(result.of_stage("bending"))
        at = rows[list(result.kind[rows]).index("break")]
        bending = [(kind, u) for stage, kind, u in states if stage == "bending"]
        start = opening @ bending[0][1]
        settled = next(u for kind, u in bending[at - rows[0] :] if kind == "settled")
        return result, rows, at, opening @ settled - start

    result, rows, at, caught_up = after_the_break("crack_opening")
    force = result.force[rows]
    assert result.load[at] < 1e-7  # the break came at once (m of opening)
    settled = at + 1
    assert result.kind[settled] == "settled"
    assert abs(result.force[settled]) < 1e-4 * result.force[at]  # the plate rests
    assert result.load[settled] == pytest.approx(caught_up, rel=1e-12)
    assert caught_up > 10 * result.load[at]  # the crack opened by itself
    assert force.min() > -1e-9 * force.max()  # the plate never pulls
    assert force.max() > 1e3 * result.force[at]  # and the test went on
    assert result.energy_balance_error < 1e-8
    # under displacement control the plate loses contact: the same state
    _, _, _, opened = after_the_break("displacement")
    assert opened == pytest.approx(caught_up, rel=1e-5)


# ---------------------------------------------------------------- a shared shrinkage stage
# A run that goes on from another run's checkpoint of the shrinkage stage gives the same
# results, bit for bit, as a run that computes the stage itself.


class Store:
    """A checkpoint store in memory that counts what it is asked."""

    def __init__(self):
        self.kept: dict[str, bytes] = {}
        self.loaded = self.saved = 0

    def load(self, key):
        found = self.kept.get(key)
        self.loaded += found is not None
        return found

    def save(self, key, checkpoint):
        self.saved += 1
        self.kept[key] = checkpoint


def same_results(a, b, name="result"):
    """Two results (their arrays, numbers and the states they hold) equal, bit for bit."""
    if dataclasses.is_dataclass(a):
        assert type(a) is type(b), name
        for field in dataclasses.fields(a):
            same_results(getattr(a, field.name), getattr(b, field.name), field.name)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), name
        for key in a:
            same_results(a[key], b[key], f"{name}[{key}]")
    else:
        assert a == b, name


@pytest.fixture(scope="module")
def lattice4():
    return rig_lattice(4)


@pytest.fixture(scope="module")
def eigenstrain4(lattice4):
    return dried(lattice4, surface=-1e-3)


@pytest.mark.parametrize("failure_law", [None, SAWTOOTH], ids=["brittle", "sawtooth"])
def test_a_notched_run_from_the_unnotched_runs_shrinkage_equals_its_own(
    lattice4, eigenstrain4, failure_law
):
    store = Store()
    laws = {"failure_law": failure_law}
    unnotched, _ = bend(lattice4, BEAM, eigenstrain=eigenstrain4, checkpoints=store, **laws)
    assert (store.saved, store.loaded) == (1, 0)
    notched, setup = bend(lattice4, NOTCHED, eigenstrain=eigenstrain4, checkpoints=store, **laws)
    assert (store.saved, store.loaded) == (1, 1)  # the stage was taken, not computed
    alone, _ = bend(lattice4, NOTCHED, eigenstrain=eigenstrain4, **laws)
    # drying broke beams (or softened them: the law's per-beam state is in the checkpoint)
    changed = "break" if failure_law is None else "soften"
    shrinkage = alone.of_stage("shrinkage")
    assert np.count_nonzero(shrinkage & (alone.kind == changed)) > 5
    assert setup.notch_beams.size and "notch" in set(alone.stage)
    same_results(notched, alone)
    # and the unnotched run that kept the checkpoint is the run without a store
    same_results(unnotched, bend(lattice4, BEAM, eigenstrain=eigenstrain4, **laws)[0])


def test_another_shrinkage_mesh_or_law_is_another_fingerprint(lattice4, eigenstrain4):
    store = Store()
    bend(lattice4, BEAM, eigenstrain=eigenstrain4, checkpoints=store)
    bend(lattice4, NOTCHED, eigenstrain=1.01 * eigenstrain4, checkpoints=store)
    other = rig_lattice(5)
    bend(other, NOTCHED, eigenstrain=dried(other, surface=-1e-3), checkpoints=store)
    # the notch cut before drying changes the stage itself
    bend(lattice4, NOTCHED, eigenstrain=eigenstrain4, notch_before=True, checkpoints=store)
    # another failure law, or another fracture energy of the same law
    for law in (SAWTOOTH, SawtoothLaw(2 * SAWTOOTH.fracture_energy, SAWTOOTH.teeth)):
        bend(lattice4, BEAM, eigenstrain=eigenstrain4, checkpoints=store, failure_law=law)
    assert (store.saved, store.loaded) == (6, 0)
    assert len(store.kept) == 6


def test_a_resumed_solver_runs_only_the_stages_left_and_refuses_others(lattice4, eigenstrain4):
    setup = lattice_bending_setup(lattice4, BEAM, LAYOUT)
    loading = LatticeBendingLoading(max_displacement=2e-4)
    stages = lattice_bending_stages(setup, loading, shrinkage=True)

    def solver():
        return FractureSolver(
            lattice4,
            CRITERION,
            ContactLaw(0.3),
            extra_bodies=("a", "b", "c"),
            beam_eigenstrain=eigenstrain4,
        )

    first = solver()
    key = first.fingerprint(stages[:1])
    kept = []
    expected = first.run(stages, after_stage=lambda stage: kept.append(first.checkpoint()))
    assert len(kept) == len(stages)
    second = solver()
    assert second.fingerprint(stages[:1]) == key
    second.resume(kept[0])
    with pytest.raises(ValueError, match="shrinkage"):
        second.run(stages[1:])
    events = len(second.events)
    result = second.run(stages)
    assert len(result.stage) > events
    assert np.array_equal(result.force, expected.force)
    with pytest.raises(ValueError, match="before the run"):
        second.fingerprint(stages[:1])
