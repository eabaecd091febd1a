"""From a volume (CT, MRI, a mask, a distance field) to a clean, outward-oriented surface mesh.

Three steps, each a pure function on arrays except the reader:

1. `read_volume` — a 3-D array and its voxel-to-world affine from NIfTI (``.nii``, ``.nii.gz``,
   through nibabel), numpy (``.npy``; ``.npz`` with ``data`` and optional ``affine`` or
   ``spacing``) or VTK image data (``.vti``, legacy ``.vtk`` structured points, through PyVista).
2. `isosurface` — the level set ``volume == level`` by marching cubes (scikit-image's Lewiner
   variant), in world coordinates: vertex ``x = A[:3, :3] @ (i, j, k) + A[:3, 3]`` for voxel
   index ``(i, j, k)`` (``data[i, j, k]``), so anisotropic voxels, rotations and flips in the
   affine are honoured.
3. `curvtensor.mesh.weld.weld` (called by `isosurface`) — coincident vertices merged, faces that repeat a vertex or
   have no area dropped, unreferenced vertices removed.

Orientation: faces are made consistent (`curvtensor.mesh.topology.orient`, should marching cubes
leave an inconsistent edge) and counter-clockwise seen from outside, where "inside" is the side with
values above the level (``inside="above"``: masks, CT densities, MRI intensities) or below it
(``inside="below"``: signed distance functions negative inside). Each connected piece of the
surface is checked against the gradient of the volume and flipped if needed, and the faces are
flipped once more when the affine has a negative determinant (a mirror: usual for NIfTI files
in radiological order), so that curvature has this library's sign: a ball of radius ``r`` gives
``k1 = k2 = +1/r`` and a spherical cavity ``-1/r``.

References
----------
W. E. Lorensen and H. E. Cline, "Marching cubes", SIGGRAPH 1987, doi:10.1145/37402.37422.
T. Lewiner et al., "Efficient implementation of marching cubes' cases with topological
guarantees", Journal of Graphics Tools 8(2), 2003, doi:10.1080/10867651.2003.10487582.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import MeshError
from ..mesh import topology
from ..mesh.weld import weld

__all__ = ["VOLUME_FORMATS", "read_volume", "isosurface", "gradient_normals"]

#: File name endings `read_volume` reads.
VOLUME_FORMATS = (".nii", ".nii.gz", ".npy", ".npz", ".vti", ".vtk")


def _ending(path: Path) -> str:
    name = path.name.lower()
    return ".nii.gz" if name.endswith(".nii.gz") else path.suffix.lower()


def read_volume(path, *, array: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Read a 3-D scalar volume and its voxel-to-world affine.

    Parameters
    ----------
    path : str or Path
        ``.nii`` / ``.nii.gz`` (nibabel; the image's ``affine``, i.e. the sform or qform, in
        its world units, usually mm), ``.npy`` (identity affine: world = voxel index),
        ``.npz`` (array ``data`` or the only array, optional ``affine`` (4, 4) or ``spacing``
        (3,)), ``.vti`` or legacy ``.vtk`` structured points (PyVista; origin, spacing and
        direction matrix).
    array : str, optional
        VTK files only: the name of the point (or cell) data array; default the active scalars,
        else the first array.

    Returns
    -------
    data : (I, J, K) float64
        ``data[i, j, k]`` is the value at voxel index ``(i, j, k)``. Trailing axes of length 1
        are dropped (a 4-D NIfTI with one volume).
    affine : (4, 4) float64
        Voxel index to world coordinates.

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file.
    ValueError
        Naming the file: an unknown extension; a file its reader cannot parse (not NIfTI, not a
        numpy file, not VTK); an ``.npz`` without ``data`` (and more than one array), or with an
        ``affine`` that is not (4, 4) / (3, 4) or a ``spacing`` that is not 3 numbers; a VTK file
        that is not image data, has no such ``array``, or whose array is not scalar; a volume
        that is not 3-D.
    ImportError
        When the reader's optional package (nibabel for NIfTI, PyVista for VTK) is missing; the
        message says ``pip install 'curvtensor[volume]'``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(2, "No such file", str(path))
    ext = _ending(path)
    affine = np.eye(4)
    if ext in (".nii", ".nii.gz"):
        nibabel = _optional("nibabel", "NIfTI volumes")
        try:
            img = nibabel.load(str(path))
            data, affine = np.asanyarray(img.dataobj), np.asarray(img.affine, dtype=np.float64)
        except Exception as exc:  # nibabel's ImageFileError, a truncated gzip (OSError, EOFError), ...
            raise MeshError(f"{path}: cannot read as NIfTI: {_said(exc)}") from None
    elif ext == ".npy":
        try:
            data = np.load(path, allow_pickle=False)
        except Exception as exc:
            raise MeshError(f"{path}: cannot read as .npy: {_said(exc)}") from None
    elif ext == ".npz":
        data, affine = _read_npz(path)
    elif ext in (".vti", ".vtk"):
        data, affine = _read_vtk_image(path, array)
    else:
        raise MeshError(f"{path}: unknown volume format {ext!r}; curvtensor reads {', '.join(VOLUME_FORMATS)}")
    data = np.asarray(data, dtype=np.float64)
    while data.ndim > 3 and data.shape[-1] == 1:
        data = data[..., 0]
    if data.ndim != 3:
        raise MeshError(f"{path}: the volume must be 3-D, got shape {data.shape}")
    if affine.shape != (4, 4):
        raise MeshError(f"{path}: the affine must be (4, 4), got {affine.shape}")
    return data, affine


def _optional(module: str, what: str):
    """Import an optional dependency, or raise ImportError with the install hint (the command
    line turns it into one line)."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"reading {what} needs {module}: pip install 'curvtensor[volume]'", name=module) from None


def _said(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _read_npz(path: Path):
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # not a zip archive, a pickled array, a truncated file, ...
        raise MeshError(f"{path}: cannot read as .npz: {_said(exc)}") from None
    names = list(arrays)
    key = "data" if "data" in names else (names[0] if len(names) == 1 else None)
    if key is None:
        raise MeshError(f"{path}: an .npz volume needs an array named 'data' (has {', '.join(names) or 'none'})")
    affine = np.eye(4)
    if "affine" in names:
        affine = np.asarray(arrays["affine"], dtype=np.float64)
        if affine.shape == (3, 4):
            affine = np.vstack([affine, [0, 0, 0, 1]])
        if affine.shape != (4, 4):
            raise MeshError(f"{path}: array 'affine' must be (4, 4) or (3, 4), got shape {affine.shape}")
    elif "spacing" in names:
        spacing = np.asarray(arrays["spacing"], dtype=np.float64).reshape(-1)
        if spacing.shape != (3,):
            raise MeshError(f"{path}: array 'spacing' must hold 3 numbers (voxel size along i, j, k), "
                             f"got {len(spacing)}")
        affine = np.diag([*spacing, 1.0])
    return arrays[key], affine


def _read_vtk_image(path: Path, array: str | None):
    pv = _optional("pyvista", "VTK images")

    try:
        img = pv.read(str(path))
    except Exception as exc:  # vtk readers raise many kinds
        raise MeshError(f"{path}: cannot read as VTK: {exc}") from None
    if not isinstance(img, pv.ImageData):
        raise MeshError(f"{path}: not VTK image data (structured points) but {type(img).__name__}")
    dims = np.array(img.dimensions)
    if hasattr(img, "index_to_physical_matrix"):  # PyVista >= 0.45
        M = np.asarray(img.index_to_physical_matrix, dtype=np.float64)
    else:
        M = np.eye(4)
        direction = np.asarray(getattr(img, "direction_matrix", np.eye(3)), dtype=np.float64)
        M[:3, :3] = direction @ np.diag(np.asarray(img.spacing, dtype=np.float64))
        M[:3, 3] = img.origin
    if array is None:
        array = img.active_scalars_name or next(iter([*img.point_data.keys(), *img.cell_data.keys()]), None)
    if array is None:
        raise MeshError(f"{path}: the image has no data arrays")
    if array in img.point_data:
        values, shape = np.asarray(img.point_data[array]), dims
    elif array in img.cell_data:  # values at cell centres: a grid one smaller, half a voxel in
        values, shape = np.asarray(img.cell_data[array]), np.maximum(dims - 1, 1)
        M = M @ np.array([[1, 0, 0, 0.5], [0, 1, 0, 0.5], [0, 0, 1, 0.5], [0, 0, 0, 1.0]])
    else:
        names = [*img.point_data.keys(), *img.cell_data.keys()]
        raise MeshError(f"{path}: no array {array!r}; it has {', '.join(names) or 'none'}")
    if values.ndim != 1:
        raise MeshError(f"{path}: array {array!r} has {values.shape[1]} components; a scalar is needed")
    return values.reshape(tuple(shape), order="F"), M


def _consistent(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Repair inconsistently oriented edges (rare after marching cubes) with `topology.orient`;
    which side is out is then decided by the gradient, since ``orient`` makes closed patches
    positive in volume, which is wrong for the wall of a cavity."""
    if not len(F):
        return F
    if topology.check(V, F).inconsistent_edges:
        F = np.asarray(topology.orient(V, F), dtype=np.int64)
    return F


def _orient_by_gradient(data: np.ndarray, V: np.ndarray, F: np.ndarray, inside: str) -> np.ndarray:
    """Flip the pieces whose faces point up the gradient (into the inside), in voxel space."""
    from scipy.ndimage import map_coordinates

    if not len(F):
        return F
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.cross(b - a, c - a)
    centre = (a + b + c) / 3.0
    grad = np.stack([map_coordinates(g, centre.T, order=1, mode="nearest") for g in np.gradient(data)], axis=1)
    # outward points to decreasing values when the inside is above the level
    agree = -np.einsum("ij,ij->i", n, grad) * (1.0 if inside == "above" else -1.0)
    labels = topology.components(F, len(V))  # pieces connected through edges
    score = np.bincount(labels, weights=agree)
    flip = score[labels] < 0
    F = F.copy()
    F[flip] = F[flip][:, ::-1]
    return F


def isosurface(
    volume,
    level: float | None = None,
    *,
    affine=None,
    spacing=None,
    inside: str = "above",
    step_size: int = 1,
    close: bool = False,
    normals: bool = False,
    sigma: float = 1.0,
):
    """The surface ``volume == level`` as a clean triangle mesh with outward normals.

    Parameters
    ----------
    volume : (I, J, K) array-like of real numbers
        ``volume[i, j, k]`` is the value at voxel index ``(i, j, k)``.
    level : float, optional
        The iso-value; default the middle of the value range. Must lie strictly inside it.
    affine : (4, 4) or (3, 4) array-like, optional
        Voxel index to world coordinates (as in NIfTI): ``x = A[:3, :3] @ ijk + A[:3, 3]``.
    spacing : (3,) positive floats, optional
        Voxel size along ``i, j, k`` (world = index * spacing), for volumes without an affine.
        Give ``affine`` or ``spacing``, not both; with neither, world = voxel index.
    inside : {"above", "below"}
        Which values are inside the object: ``"above"`` the level (default: masks, densities)
        or ``"below"`` it (signed distance negative inside). Normals point to the outside.
    step_size : int, >= 1
        Marching cubes step in voxels: larger is coarser and faster.
    close : bool
        Pad the volume with one layer of outside voxels first, so that an object touching the
        volume's border gets a closed surface (flat caps one voxel beyond the border, with sharp
        edges: expect high curvature along them). Default False: open there.
    normals : bool
        Also return the vertex normals of the volume's smoothed gradient (`gradient_normals`
        with ``sigma``), to pass to `curvtensor.curvature` as ``normals=``. Default False.
    sigma : float, >= 0
        With ``normals=True``: the standard deviation, in voxels, of the Gaussian the volume is
        smoothed with before its gradient is taken (0: the raw volume). Default 1.

    Returns
    -------
    vertices : (n, 3) float64
        World coordinates (units of the affine or spacing, e.g. mm).
    faces : (m, 3) int64
        Counter-clockwise seen from outside; no repeated or coincident vertices, no zero-area
        faces, every vertex referenced. Where the object touches the volume's border the surface
        is open, unless ``close=True``.
    vertex_normals : (n, 3) float64
        Only with ``normals=True``: unit outward normals in world coordinates (see
        `gradient_normals`); NaN where the smoothed gradient is zero.

    Raises
    ------
    ValueError
        Naming the argument: a volume that is not 3-D, finite and at least 2 voxels along each
        axis; a level outside the value range; a bad affine, spacing, inside or step_size.

    Examples
    --------
    >>> import numpy as np
    >>> from curvtensor.io.volume import isosurface
    >>> i, j, k = np.mgrid[:40, :40, :40]
    >>> ball = 10.0 - np.sqrt((i - 19.5) ** 2 + (j - 19.5) ** 2 + (k - 19.5) ** 2)
    >>> V, F = isosurface(ball, 0.0, spacing=(0.5, 0.5, 0.5))   # a ball of radius 5
    >>> bool(abs(np.linalg.norm(V - 9.75, axis=1).mean() - 5.0) < 0.01)
    True
    """
    from skimage.measure import marching_cubes

    data = np.asarray(volume, dtype=np.float64)
    if data.ndim != 3:
        raise MeshError(f"volume must be a 3-D array, got shape {data.shape}")
    if min(data.shape) < 2:
        raise MeshError(f"volume must have at least 2 voxels along each axis, got shape {data.shape}")
    finite = np.isfinite(data)
    if not finite.all():
        raise MeshError(f"volume has {int((~finite).sum())} NaN or infinite values")
    if inside not in ("above", "below"):
        raise ValueError(f"inside must be 'above' or 'below', got {inside!r}")
    if int(step_size) != step_size or step_size < 1:
        raise ValueError(f"step_size must be an integer >= 1, got {step_size!r}")
    sigma = _sigma(sigma)
    lo, hi = float(data.min()), float(data.max())
    if level is None:
        level = 0.5 * (lo + hi)
    level = float(level)
    if not lo < level < hi:
        raise ValueError(f"level must lie strictly between the volume's min {lo:g} and max {hi:g}, got {level:g}")
    A = _affine(affine, spacing)
    if close:
        outside = lo - 1.0 if inside == "above" else hi + 1.0
        data = np.pad(data, 1, mode="constant", constant_values=outside)
        A = A @ np.array([[1, 0, 0, -1], [0, 1, 0, -1], [0, 0, 1, -1], [0, 0, 0, 1.0]])

    V, F, _, _ = marching_cubes(
        data, level, step_size=int(step_size), allow_degenerate=False, gradient_direction="descent"
    )
    V, F = weld(V, F)
    F = _consistent(V, F)
    F = _orient_by_gradient(data, V, F, inside)
    N = _gradient_normals(data, V, A, inside, sigma) if normals else None
    V = V @ A[:3, :3].T + A[:3, 3]
    if np.linalg.det(A[:3, :3]) < 0:  # a mirror reverses every face's turning sense
        F = F[:, ::-1]
    V, F = np.ascontiguousarray(V), np.ascontiguousarray(F, dtype=np.int64)
    return (V, F, N) if normals else (V, F)


def _sigma(sigma) -> float:
    try:
        sigma = float(sigma)
    except (TypeError, ValueError):
        raise ValueError(f"sigma must be a number of voxels >= 0, got {sigma!r}") from None
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma must be a number of voxels >= 0, got {sigma!r}")
    return sigma


def gradient_normals(volume, vertices, *, affine=None, spacing=None, inside: str = "above", sigma: float = 1.0) -> np.ndarray:
    """Vertex normals from the gradient of the volume smoothed by a Gaussian.

    The volume is smoothed by a Gaussian of standard deviation ``sigma`` voxels (scipy's
    ``gaussian_filter``, borders by reflection), its gradient taken by central differences in
    voxel index space (``numpy.gradient``) and interpolated trilinearly at the vertices; a
    gradient ``g`` in index space is the world-space normal direction ``A^-T g`` (``A`` the 3x3
    part of the affine), so anisotropic voxels and rotations are honoured. On an iso-surface of
    a binary mask the smoothing is what gives the normals a meaning (the raw 0/1 volume's
    gradient only knows the voxel faces); docs/methods.md measures the choice.

    Parameters
    ----------
    volume : (I, J, K) array-like of real numbers
    vertices : (n, 3) float
        World coordinates, as returned by `isosurface` with the same ``affine`` / ``spacing``.
    affine, spacing, inside
        As for `isosurface`; ``inside`` says which way is out (down the values for "above").
    sigma : float, >= 0
        The Gaussian's standard deviation in voxels; 0 takes the raw volume's gradient.

    Returns
    -------
    (n, 3) float64
        Unit outward normals; NaN rows where the smoothed gradient is zero (far from any
        change of value), which `curvtensor.curvature` treats as vertices without a normal.

    Raises
    ------
    ValueError
        Naming the argument: a bad affine, spacing, inside or sigma.
    MeshError
        A volume that is not a finite 3-D array, vertices that are not (n, 3) finite numbers.
    """
    from ..mesh.polygons import as_vertices

    data = np.asarray(volume, dtype=np.float64)
    if data.ndim != 3 or not np.isfinite(data).all():
        raise MeshError(f"volume must be a finite 3-D array, got shape {data.shape}")
    if inside not in ("above", "below"):
        raise ValueError(f"inside must be 'above' or 'below', got {inside!r}")
    A = _affine(affine, spacing)
    V = as_vertices(vertices)
    ijk = (V - A[:3, 3]) @ np.linalg.inv(A[:3, :3]).T
    return _gradient_normals(data, ijk, A, inside, _sigma(sigma))


def _gradient_normals(data: np.ndarray, ijk: np.ndarray, A: np.ndarray, inside: str, sigma: float) -> np.ndarray:
    """(n, 3) unit outward world normals at voxel-index points ``ijk`` (see `gradient_normals`)."""
    from scipy.ndimage import gaussian_filter, map_coordinates

    smooth = gaussian_filter(data, sigma) if sigma > 0 else data
    grad = np.stack([map_coordinates(g, ijk.T, order=1, mode="nearest") for g in np.gradient(smooth)], axis=1)
    N = grad @ np.linalg.inv(A[:3, :3])  # row vectors: (A^-T g)^T = g^T A^-1
    if inside == "above":  # the outside is where the values fall
        N = -N
    length = np.linalg.norm(N, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        N = N / length[:, None]
    N[~(length > 0)] = np.nan
    return N


def _affine(affine, spacing) -> np.ndarray:
    if affine is not None and spacing is not None:
        raise ValueError("affine, spacing: give one of them, not both (an affine holds the spacing)")
    if affine is not None:
        A = np.asarray(affine, dtype=np.float64)
        if A.shape == (3, 4):
            A = np.vstack([A, [0, 0, 0, 1]])
        if A.shape != (4, 4) or not np.isfinite(A).all():
            raise ValueError(f"affine must be a finite (4, 4) or (3, 4) array, got shape {A.shape}")
        if abs(np.linalg.det(A[:3, :3])) < 1e-300:
            raise ValueError("affine is singular: its 3x3 part has determinant 0")
        return A
    A = np.eye(4)
    if spacing is not None:
        s = np.asarray(spacing, dtype=np.float64).reshape(-1)
        if s.shape != (3,) or not np.isfinite(s).all() or (s <= 0).any():
            raise ValueError(f"spacing must be 3 positive numbers, got {np.asarray(spacing).tolist()}")
        A[:3, :3] = np.diag(s)
    return A
