"""Synthetic crack images drawn from known polygon cells, for tests and demos.

A Voronoi tessellation of Poisson-disk seeds stands for a shrinkage crack network:
its cells, areas and equivalent radii are known exactly, and its edges are drawn as
cracks (:func:`~beamparticle.imaging.render.render_cracks`). Two looks:

- :func:`draw_tessellation`, the clean generator: cracks of a few pixels on an even
  surface, with optional gaps, blur, noise and a linear light gradient;
- :func:`draw_photograph`, the look of a photograph of a dried concrete face
  (:class:`PhotoLook`): thin cracks (about 100 µm) with gaps, a mottled paste and
  aggregate texture at the scale of millimetres, dark round air voids, optical blur,
  a vignette, sensor noise and optional JPEG compression. Everything but the noise
  is a function of position in m, so the same surface drawn at two pixel sizes is
  the same surface seen by two cameras.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from beamparticle.errors import InputError
from beamparticle.imaging.render import image_shape, render_cracks
from beamparticle.imaging.units import Pixels, Size, in_pixels

__all__ = [
    "CrackCells",
    "voronoi_tessellation",
    "SyntheticImage",
    "draw_tessellation",
    "PhotoLook",
    "draw_photograph",
]


@dataclass(frozen=True)
class CrackCells:
    """Convex polygons tiling the rectangle `extent` ``(xmin, ymin, xmax, ymax)`` (m).

    ``polygons`` is an array of shapely polygons, ``seeds`` the ``(n, 2)`` points whose
    Voronoi cells they are (clipped to `extent`), ``seed_density`` the number of seeds
    per unit area (1/m²); the other attributes are derived.
    """

    polygons: np.ndarray
    seeds: np.ndarray
    extent: tuple[float, float, float, float]
    seed_density: float

    @property
    def areas(self) -> np.ndarray:
        """Area of each polygon (m²)."""
        import shapely

        return shapely.area(self.polygons)

    @property
    def perimeters(self) -> np.ndarray:
        """Perimeter of each polygon (m)."""
        import shapely

        return shapely.length(self.polygons)

    @property
    def equivalent_radii(self) -> np.ndarray:
        """``sqrt(area / pi)`` of each polygon (m)."""
        return np.sqrt(self.areas / np.pi)

    @property
    def centroids(self) -> np.ndarray:
        """``(n, 2)`` centroid of each polygon (m)."""
        import shapely

        return shapely.get_coordinates(shapely.centroid(self.polygons))

    @property
    def interior(self) -> np.ndarray:
        """Mask of the polygons that do not touch the rectangle's border."""
        import shapely

        bounds = shapely.bounds(self.polygons)
        xmin, ymin, xmax, ymax = self.extent
        tolerance = 1e-9 * max(xmax - xmin, ymax - ymin)
        return (
            (bounds[:, 0] > xmin + tolerance)
            & (bounds[:, 1] > ymin + tolerance)
            & (bounds[:, 2] < xmax - tolerance)
            & (bounds[:, 3] < ymax - tolerance)
        )

    @property
    def area(self) -> float:
        """Area of the rectangle `extent` (m²)."""
        xmin, ymin, xmax, ymax = self.extent
        return (xmax - xmin) * (ymax - ymin)

    @property
    def crack_length_density(self) -> float:
        """Length of the cracks (the shared edges, gaps included) per unit area (m/m²)."""
        edges = self.edges
        return float(np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1).sum()) / self.area

    @property
    def edges(self) -> np.ndarray:
        """``(m, 2, 2)`` the edges shared by two polygons, each once (the frame excluded)."""
        import shapely

        xy, owner = shapely.get_coordinates(self.polygons, return_index=True)
        same = owner[1:] == owner[:-1]  # consecutive vertices of one ring
        starts, ends = xy[:-1][same], xy[1:][same]
        xmin, ymin, xmax, ymax = self.extent
        scale = max(xmax - xmin, ymax - ymin)
        tolerance = 1e-9 * scale
        on_frame = np.zeros(starts.shape[0], dtype=bool)
        for axis, bound in ((0, xmin), (0, xmax), (1, ymin), (1, ymax)):
            on_frame |= (np.abs(starts[:, axis] - bound) < tolerance) & (
                np.abs(ends[:, axis] - bound) < tolerance
            )
        # each interior edge appears twice (once per polygon, reversed): keep one copy
        swap = (starts[:, 0] > ends[:, 0]) | (
            (starts[:, 0] == ends[:, 0]) & (starts[:, 1] > ends[:, 1])
        )
        low = np.where(swap[:, None], ends, starts)
        high = np.where(swap[:, None], starts, ends)
        keys = np.round(np.hstack([low, high]) / tolerance).astype(np.int64)
        _, unique = np.unique(keys[~on_frame], axis=0, return_index=True)
        chosen = np.flatnonzero(~on_frame)[np.sort(unique)]
        return np.stack([low[chosen], high[chosen]], axis=1)


def voronoi_tessellation(
    extent: tuple[float, float, float, float],
    *,
    min_distance: float,
    rng: np.random.Generator,
    margin: float | None = None,
) -> CrackCells:
    """Return the Voronoi tessellation of Poisson-disk seeds, clipped to `extent`.

    Seeds are at least `min_distance` (m) apart and fill `extent` grown by `margin`
    (``scipy.stats.qmc.PoissonDisk``; default margin ``3 min_distance``), so that
    the rectangle is a window on a larger, statistically uniform pattern, as a
    photograph is of a surface: the cells it cuts are not distorted by its border.
    The mean cell area is about ``1.5 min_distance²``, and cell sizes vary little,
    like shrinkage crack cells.
    """
    import shapely
    from scipy.stats import qmc

    xmin, ymin, xmax, ymax = (float(v) for v in extent)
    if not (min_distance > 0 and 2 * min_distance < min(xmax - xmin, ymax - ymin)):
        raise InputError(
            f"expected 0 < min_distance < half the smaller side, got {min_distance}",
            key="min_distance",
        )
    grow = 3 * min_distance if margin is None else float(margin)
    low = [xmin - grow, ymin - grow]
    high = [xmax + grow, ymax + grow]
    engine = qmc.PoissonDisk(2, radius=min_distance, l_bounds=low, u_bounds=high, rng=rng)
    seeds = engine.fill_space()
    # not geometry.tessellation.tessellate: it builds a specimen's lattice (seeds mirrored
    # across the sides so that the cells end on them, slivers, notch crossings, beams),
    # while this is a window on an unbounded pattern, cells cut by the frame: one
    # Voronoi diagram and one intersection
    frame = shapely.box(xmin, ymin, xmax, ymax)
    cells = shapely.get_parts(
        shapely.voronoi_polygons(
            shapely.multipoints(seeds), extend_to=shapely.box(*low, *high), ordered=True
        )
    )
    clipped = shapely.intersection(cells, frame)
    inside = ~shapely.is_empty(clipped) & (shapely.area(clipped) > 0)
    return CrackCells(
        polygons=clipped[inside],
        seeds=seeds[inside],
        extent=(xmin, ymin, xmax, ymax),
        seed_density=seeds.shape[0] / ((high[0] - low[0]) * (high[1] - low[1])),
    )


@dataclass(frozen=True)
class SyntheticImage:
    """A drawn crack image and the truth it was drawn from.

    Attributes
    ----------
    image : ndarray
        ``(rows, cols)`` grey image in [0, 1], cracks dark.
    pixel_size : float
        side of a pixel (m).
    cells : CrackCells
        the polygons whose edges are the cracks.
    segments, openings : ndarray
        the segments drawn (m; edges with a gap are two segments) and their widths (m).
    voids : ndarray
        ``(k, 3)`` air voids drawn: centre x, y and diameter (m); none in a clean image.
    """

    image: np.ndarray
    pixel_size: float
    cells: CrackCells
    segments: np.ndarray
    openings: np.ndarray
    voids: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))


def _cut_gaps(edges, *, fraction, gap, rng):
    """Return the segments of `edges` with a gap of length `gap` (m) in a `fraction` of them."""
    length = np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1)
    # a gap needs room on both sides so that it does not open a junction
    eligible = length > 4 * gap
    gapped = eligible & (rng.random(edges.shape[0]) < fraction)
    centre = rng.uniform(0.3, 0.7, size=edges.shape[0])
    half = np.where(gapped, gap / 2 / np.maximum(length, 1e-300), 0.0)
    direction = edges[:, 1] - edges[:, 0]
    cut_start = edges[:, 0] + (centre - half)[:, None] * direction
    cut_end = edges[:, 0] + (centre + half)[:, None] * direction
    whole = edges[~gapped]
    before = np.stack([edges[gapped, 0], cut_start[gapped]], axis=1)
    after = np.stack([cut_end[gapped], edges[gapped, 1]], axis=1)
    return (
        np.concatenate([whole, before, after]),
        np.concatenate([np.flatnonzero(~gapped), np.flatnonzero(gapped), np.flatnonzero(gapped)]),
        int(gapped.sum()),
    )


_CRACK_WIDTH = (Pixels(2), Pixels(4))
_GAP_LENGTH = Pixels(3)
_NO_BLUR = Pixels(0)


def draw_tessellation(
    cells: CrackCells,
    *,
    pixel_size: float,
    crack_width: tuple[Size, Size] = _CRACK_WIDTH,
    gap_fraction: float = 0.0,
    gap_length: Size = _GAP_LENGTH,
    blur: Size = _NO_BLUR,
    noise: float = 0.0,
    light_gradient: float = 0.0,
    rng: np.random.Generator,
) -> SyntheticImage:
    """Return the image of the edges of `cells` drawn as cracks.

    Parameters
    ----------
    pixel_size : float
        side of a pixel (m).
    crack_width : tuple of float or Pixels, optional
        ``(narrowest, widest)``: each edge's width is uniform between them (m or px).
    gap_fraction, gap_length : float or Pixels, optional
        fraction of the edges (long enough) broken by one gap of `gap_length`.
    blur : float or Pixels, optional
        standard deviation of the Gaussian blur (m or px), the optics.
    noise : float, optional
        standard deviation of the Gaussian grey-level noise (grey levels in [0, 1]).
    light_gradient : float, optional
        relative loss of light from the top-left to the bottom-right corner
        (0: even light; 0.5: the far corner gets half the light).
    rng : numpy.random.Generator
        random generator (widths, gaps, noise).
    """
    from scipy import ndimage

    if not 0 <= gap_fraction <= 1:
        raise InputError(
            f"expected 0 <= gap_fraction <= 1, got {gap_fraction}", key="gap_fraction"
        )
    if not 0 <= light_gradient < 1:
        raise InputError(
            f"expected 0 <= light_gradient < 1, got {light_gradient}", key="light_gradient"
        )
    if noise < 0:
        raise InputError(f"expected a non-negative noise, got {noise}", key="noise")
    narrow = in_pixels(crack_width[0], pixel_size, key="crack_width") * pixel_size
    wide = in_pixels(crack_width[1], pixel_size, key="crack_width") * pixel_size
    gap = in_pixels(gap_length, pixel_size, key="gap_length") * pixel_size
    edges = cells.edges
    widths = rng.uniform(min(narrow, wide), max(narrow, wide), size=edges.shape[0])
    segments, owner, _ = _cut_gaps(edges, fraction=gap_fraction, gap=gap, rng=rng)
    openings = widths[owner]
    image = render_cracks(segments, openings, pixel_size=pixel_size, extent=cells.extent)
    sigma = in_pixels(blur, pixel_size, key="blur")
    if sigma > 0:
        image = ndimage.gaussian_filter(image, sigma)
    if light_gradient > 0:
        rows, cols = image_shape(cells.extent, pixel_size)
        ramp = (np.arange(rows)[:, None] / rows + np.arange(cols)[None, :] / cols) / 2
        image = image * (1.0 - light_gradient * ramp)
    if noise > 0:
        image = image + rng.normal(0.0, noise, size=image.shape)
    return SyntheticImage(
        image=np.clip(image, 0.0, 1.0),
        pixel_size=pixel_size,
        cells=cells,
        segments=segments,
        openings=openings,
    )


#: grey level of the uncracked surface and reflectance of a crack and of a void
#: relative to it (shadowed cavities, about as dark as each other)
_SURFACE_GREY = 0.8
_CRACK_GREY = 0.2
_VOID_REFLECTANCE = 0.3


@dataclass(frozen=True, kw_only=True)
class PhotoLook:
    """How a photograph of a dried concrete face looks, beyond its crack network.

    Defaults: a face photographed at about 50 µm per pixel, as in the reference
    study: drying cracks about 100 µm wide, 30 % of the crack edges interrupted,
    a mottled background at the millimetre scale, air voids of 0.15-0.6 mm, blur of
    about one pixel, the light falling to 65 % in the corners.

    Attributes
    ----------
    crack_width : tuple of float or Pixels
        ``(narrowest, widest)`` crack width (m or px): each edge's width is uniform
        between them.
    gap_fraction : float
        fraction of the edges (long enough) broken by one gap of `gap_length`.
    gap_length : float or Pixels
        length of a gap (m or px).
    texture_scale : float
        correlation length of the mottling (m): the standard deviation of the
        Gaussian kernel smoothing a white noise.
    texture_contrast : float
        relative standard deviation of the surface reflectance (0: even surface).
    void_density : float
        air voids per unit area (1/m²), a Poisson number at uniform positions.
    void_diameter : tuple of float
        ``(smallest, largest)`` void diameter (m); log-uniform between them.
    blur : float or Pixels
        standard deviation of the Gaussian blur of the optics (m or px).
    vignette : float
        relative loss of light from the centre to the corners (quadratic in the
        distance; 0.35: 65 % of the light in the corners).
    noise : float
        standard deviation of the Gaussian sensor noise (grey levels in [0, 1]).
    jpeg_quality : int or None
        JPEG compression at this quality (1-95, as Pillow), or none.
    """

    crack_width: tuple[Size, Size] = (7e-5, 1.5e-4)
    gap_fraction: float = 0.3
    gap_length: Size = 3e-4
    texture_scale: float = 1e-3
    texture_contrast: float = 0.1
    void_density: float = 4e4
    void_diameter: tuple[float, float] = (1.5e-4, 6e-4)
    blur: Size = field(default_factory=lambda: Pixels(1))
    vignette: float = 0.35
    noise: float = 0.02
    jpeg_quality: int | None = None

    def __post_init__(self) -> None:
        checks = (
            ("texture_scale", self.texture_scale > 0, "a positive length (m)"),
            ("texture_contrast", 0 <= self.texture_contrast < 0.5, "0 <= contrast < 0.5"),
            ("void_density", self.void_density >= 0, "a non-negative density (1/m²)"),
            (
                "void_diameter",
                0 < self.void_diameter[0] <= self.void_diameter[1],
                "0 < smallest <= largest (m)",
            ),
            ("vignette", 0 <= self.vignette < 1, "0 <= vignette < 1"),
            ("noise", self.noise >= 0, "a non-negative noise"),
            (
                "jpeg_quality",
                self.jpeg_quality is None or 1 <= self.jpeg_quality <= 95,
                "a quality from 1 to 95, or None",
            ),
        )
        for key, valid, expected in checks:
            if not valid:
                raise InputError(f"expected {expected}, got {getattr(self, key)}", key=key)


def _smooth_field(extent, pixel_size: float, scale: float, rng) -> np.ndarray:
    """Return a unit-variance Gaussian random field of correlation length `scale` (m).

    White noise on a grid of spacing ``scale / 2`` fixed in m, smoothed by a Gaussian
    of standard deviation `scale`, then interpolated (cubic splines, one axis at a
    time) at the pixel centres: the same field at any pixel size.
    """
    from scipy.interpolate import make_interp_spline
    from scipy.ndimage import gaussian_filter

    rows, cols = image_shape(extent, pixel_size)
    xmin, _, _, ymax = extent
    spacing, margin = scale / 2, 4 * scale
    width, height = cols * pixel_size, rows * pixel_size
    grid_x = xmin - margin + spacing * np.arange(math.ceil((width + 2 * margin) / spacing) + 1)
    grid_y = ymax + margin - spacing * np.arange(math.ceil((height + 2 * margin) / spacing) + 1)
    noise = gaussian_filter(rng.standard_normal((grid_y.size, grid_x.size)), scale / spacing)
    noise /= noise.std()
    centre_x = xmin + (np.arange(cols) + 0.5) * pixel_size
    centre_y = ymax - (np.arange(rows) + 0.5) * pixel_size
    # splines need increasing knots: the grid's y decreases with the row, as images do
    along_y = make_interp_spline(grid_y[::-1], noise[::-1], k=3, axis=0)(centre_y)
    return make_interp_spline(grid_x, along_y, k=3, axis=1)(centre_x)


def _voids(extent, look: PhotoLook, rng) -> np.ndarray:
    """Return ``(k, 3)`` voids: uniform centres (m), log-uniform diameters (m)."""
    xmin, ymin, xmax, ymax = extent
    count = rng.poisson(look.void_density * (xmax - xmin) * (ymax - ymin))
    centres = rng.uniform((xmin, ymin), (xmax, ymax), size=(count, 2))
    low, high = np.log(look.void_diameter)
    diameters = np.exp(rng.uniform(low, high, size=count))
    return np.column_stack([centres, diameters])


def _vignette(shape: tuple[int, int], loss: float) -> np.ndarray:
    """Return the light at each pixel: 1 at the centre, ``1 - loss`` in the corners."""
    rows, cols = shape
    x = (np.arange(cols) + 0.5) / cols - 0.5
    y = (np.arange(rows) + 0.5) / rows - 0.5
    return 1.0 - loss * (x[None, :] ** 2 + y[:, None] ** 2) / 0.5


def _jpeg(image: np.ndarray, quality: int) -> np.ndarray:
    """Return `image` (grey in [0, 1]) after a JPEG round trip at `quality`."""
    import imageio.v3 as iio
    from skimage import util

    encoded = iio.imwrite("<bytes>", util.img_as_ubyte(image), extension=".jpg", quality=quality)
    return util.img_as_float64(iio.imread(encoded))


def draw_photograph(
    cells: CrackCells,
    *,
    pixel_size: float,
    look: PhotoLook | None = None,
    rng: np.random.Generator,
) -> SyntheticImage:
    """Return a photograph-like image of the edges of `cells` as cracks on concrete.

    The cracks (:func:`draw_tessellation` with `look`'s widths and gaps), the air
    voids (dark disks, drawn over the cracks as well) and the mottled texture make
    the surface's reflectance; the optics blur it, the light falls off towards the
    corners, the sensor adds noise, and JPEG (if asked) compresses it.

    Parameters
    ----------
    cells : CrackCells
        the cells whose shared edges are the cracks (none: a surface without crack).
    pixel_size : float
        side of a pixel (m).
    look : PhotoLook, optional
        the surface and camera; default :class:`PhotoLook`.
    rng : numpy.random.Generator
        random generator (widths, gaps, voids, texture, then noise: for one seed,
        only the noise depends on the pixel size).
    """
    from scipy import ndimage

    look = look or PhotoLook()
    drawn = draw_tessellation(
        cells,
        pixel_size=pixel_size,
        crack_width=look.crack_width,
        gap_fraction=look.gap_fraction,
        gap_length=look.gap_length,
        rng=rng,
    )
    cracks = (drawn.image - _CRACK_GREY) / (_SURFACE_GREY - _CRACK_GREY)  # 1 off the cracks
    crack_reflectance = _CRACK_GREY / _SURFACE_GREY + (1 - _CRACK_GREY / _SURFACE_GREY) * cracks
    voids = _voids(cells.extent, look, rng)
    void_reflectance = render_cracks(
        np.repeat(voids[:, None, :2], 2, axis=1),
        voids[:, 2],
        pixel_size=pixel_size,
        extent=cells.extent,
        min_width=0.0,
        surface=1.0,
        crack=_VOID_REFLECTANCE,
    )
    image = _SURFACE_GREY * crack_reflectance * void_reflectance
    if look.texture_contrast > 0:
        texture = _smooth_field(cells.extent, pixel_size, look.texture_scale, rng)
        image *= np.clip(1.0 + look.texture_contrast * texture, 0.05, None)
    sigma = in_pixels(look.blur, pixel_size, key="blur")
    if sigma > 0:
        image = ndimage.gaussian_filter(image, sigma)
    image *= _vignette(image.shape, look.vignette)
    if look.noise > 0:
        image = image + rng.normal(0.0, look.noise, size=image.shape)
    image = np.clip(image, 0.0, 1.0)
    if look.jpeg_quality is not None:
        image = _jpeg(image, look.jpeg_quality)
    return SyntheticImage(
        image=image,
        pixel_size=pixel_size,
        cells=cells,
        segments=drawn.segments,
        openings=drawn.openings,
        voids=voids,
    )
