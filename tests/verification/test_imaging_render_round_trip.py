"""Rendering round trip: polygonal crack cells drawn by ``render_cracks`` the way a
surface cracking run draws its lattice cracks (openings far below a pixel: every crack
one pixel wide) and analysed with the default options of ``analyze-image`` give back
the cells away from the border, once each, with their equivalent radii within 3 %."""

import numpy as np
import pytest
import shapely

from beamparticle.imaging import AnalysisOptions, analyze_cracks, render_cracks
from beamparticle.imaging.synthetic import voronoi_tessellation

PIXEL = 50e-6
EXTENT = (0.0, 0.0, 0.05, 0.04)


@pytest.mark.parametrize("seed", [1, 2])
def test_rendered_cells_come_back_with_their_radii(seed):
    tessellation = voronoi_tessellation(EXTENT, min_distance=3e-3, rng=np.random.default_rng(seed))
    edges = tessellation.edges
    image = render_cracks(edges, np.zeros(len(edges)), pixel_size=PIXEL, extent=EXTENT)
    result = analyze_cracks(image, AnalysisOptions(pixel_size=PIXEL, ks_samples=0))
    frame = shapely.box(*EXTENT).boundary
    inside = shapely.distance(tessellation.polygons, frame) > 2 * PIXEL
    rows = image.shape[0]
    centre = tessellation.centroids[inside]
    labels = result.regions.labels[
        np.floor(rows - centre[:, 1] / PIXEL).astype(int),
        np.floor(centre[:, 0] / PIXEL).astype(int),
    ]
    assert np.all(labels > 0) and np.unique(labels).size == inside.sum()
    assert result.regions.count == inside.sum()
    measured = result.regions.equivalent_radius[labels - 1]
    np.testing.assert_allclose(measured, tessellation.equivalent_radii[inside], rtol=0.03)
