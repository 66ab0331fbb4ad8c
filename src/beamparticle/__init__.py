"""beamparticle: drying shrinkage cracking of concrete, from drying to bending strength.

From Python, as from the command line (:mod:`beamparticle.api`)::

    import beamparticle as bp

    config = bp.load("examples/three_point_bending.toml", {"failure.critical_strain": 1.4e-4})
    run = bp.run(config, quick=True)            # a Run: .path, .summary, .table(name)
    run.results["peak_force_N"]
    bp.campaign("examples/reference_study.toml", quick=True)
    bp.analyze_image("photo.png", pixel_size=50e-6)

Subpackages, one per stage of the pipeline:

``geometry``
    specimens (beam, notch), seed placement, Voronoi cells clipped to the specimen,
    Delaunay beams between cells that share a facet.
``lattice``
    the beam-particle model: Euler-Bernoulli beam element, assembly, eigenstrain loads,
    calibration of beam properties, failure criterion, facet contact with Coulomb
    friction, event-driven quasi-static solver, sparse factorisation backends.
``drying``
    moisture transport by finite elements: Kelvin law, van Genuchten retention curve,
    Mualem relative permeability, transient solver, shrinkage strain.
``continuum``
    finite element mechanics with the Mazars damage model.
``coupling``
    finite element fields to the lattice (shrinkage strain at the cell seeds).
``imaging``
    crack image analysis (binarise, skeletonise, close, label regions, Weibull fit) and
    rendering of simulated crack patterns.
``studies``
    the virtual experiments run by ``beamparticle run STUDY.toml``.
``campaigns``
    Monte Carlo campaigns (cases x random meshes, calibration) on dask.distributed.
``io``
    run directories, CSV/JSON tables, VTU files for ParaView, figures.

Top-level modules: ``api`` (:func:`load`, :func:`run`, :func:`campaign`,
:func:`analyze_image`, imported on first use), ``config`` (study files), ``study``
(registry and runner), ``cli`` and ``commands`` (the ``beamparticle`` command).
"""

from beamparticle.version import __version__

#: the public API, imported from :mod:`beamparticle.api` on first use (importing the
#: package loads neither numpy's dependants nor the models)
_API = ("Run", "analyze_image", "campaign", "load", "run")

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    if name in _API:
        from beamparticle import api

        return getattr(api, name)
    raise AttributeError(f"module 'beamparticle' has no attribute {name!r}")
