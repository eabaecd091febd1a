"""The mesh: vertex and face arrays, their validation, and the polygon storage every kernel reads.

A mesh is a pair ``(vertices, faces)`` as in Section 4 of Taubin (1995): a list of vertices
``V = {v_i}`` and a list of faces ``F = {f_k}``, each face a list of vertex indices.

Faces are stored as `Polygons`, a compressed-row layout (``offsets``, ``indices``): face ``f``
is ``indices[offsets[f]:offsets[f + 1]]``. When every face has the same number ``k`` of vertices
(triangles, quads) ``size == k`` and kernels index ``indices[f * k:(f + 1) * k]`` directly.

Validation here runs before any compiled kernel touches the arrays: anything that could make a
kernel read out of bounds or produce NaN raises `MeshError` naming the problem and where.
"""

from __future__ import annotations

from numbers import Integral

import numpy as np
from numba import njit

from ..errors import MeshError

_NO_OFFSETS = np.zeros(0, dtype=np.int64)

__all__ = ["Polygons", "as_vertices", "as_polygons", "repeats_a_vertex", "referenced_vertices", "undirected_edges"]


class Polygons:
    """Faces of a mesh in compressed-row form: what `curvtensor.load` returns for faces of mixed
    sizes, and what every function taking ``faces`` accepts.

    ``Polygons(offsets, indices)``, the layout of VTK's cell arrays (connectivity and offsets)
    and of SciPy's CSR rows: face ``f`` is ``indices[offsets[f]:offsets[f + 1]]``. Built from a
    list of faces by `as_polygons` (``as_polygons([[0, 1, 2, 3], [1, 4, 2]], 5)``). The third
    argument ``size`` is the common number of vertices when every face has it (else 0), found
    from ``offsets`` when omitted; ``offsets`` may be None when every face has ``size``
    vertices (it is then built on first use: kernels that walk faces of one size do not need it).

    It reads like the list of faces it stands for: ``len(P)`` faces, ``P[f]`` the (k_f,) int64
    view of face ``f``, ``for face in P``; `to_list` gives lists of ints, `as_array` the (m, k)
    array when the sizes agree. It is immutable (the arrays are shared, not copied; do not
    write into them).

    Attributes
    ----------
    offsets : (m + 1,) int64
        Face ``f`` is ``indices[offsets[f]:offsets[f + 1]]``; ``offsets[0] == 0``.
    indices : (offsets[-1],) int64
        Vertex indices of all faces, concatenated, each face in its stored (orientation) order.
    size : int
        ``k`` when every face has ``k`` vertices, ``0`` for mixed polygons.
    kernel_offsets : (m + 1,) or (0,) int64
        What the compiled kernels take with ``indices`` and ``size`` (see
        `curvtensor.mesh.kernels.face_range`): ``offsets``, or an empty array when ``size > 0``,
        where face ``f`` is ``indices[f * size:(f + 1) * size]`` (saves 8 bytes per face).
    """

    __slots__ = ("_offsets", "indices", "size")

    def __init__(self, offsets, indices, size: int | None = None):
        if offsets is None and not size:
            raise ValueError("Polygons: offsets are needed for faces of mixed sizes")
        if size is None:
            size = _common_size(np.diff(np.asarray(offsets)))
        object.__setattr__(self, "_offsets", offsets)
        object.__setattr__(self, "indices", indices)
        object.__setattr__(self, "size", size)

    def __setattr__(self, name, value):
        raise AttributeError(f"Polygons is immutable: cannot set {name!r}")

    def __repr__(self) -> str:
        return f"Polygons(n_faces={self.n_faces}, size={self.size})"

    def __len__(self) -> int:
        return self.n_faces

    def __getitem__(self, f) -> np.ndarray:
        """The (k_f,) vertex indices of face ``f`` (an integer; negative counts from the end)."""
        if not isinstance(f, Integral):
            raise TypeError(f"Polygons indices are face numbers (integers), not {type(f).__name__}; "
                            "use select() for a mask")
        m = self.n_faces
        if not -m <= f < m:
            raise IndexError(f"face {f} of {m}")
        return self.face(int(f) % m)

    def __iter__(self):
        if self.size:
            yield from self.as_array()
            return
        idx, off = self.indices, self.offsets.tolist()
        for a, b in zip(off[:-1], off[1:]):
            yield idx[a:b]

    def __reduce__(self):
        return (Polygons, (self._offsets, self.indices, self.size))

    @property
    def offsets(self) -> np.ndarray:
        if self._offsets is None:
            k = self.size
            object.__setattr__(self, "_offsets", np.arange(0, len(self.indices) + 1, k, dtype=np.int64))
        return self._offsets

    @property
    def kernel_offsets(self) -> np.ndarray:
        if self._offsets is None:
            return _NO_OFFSETS
        return self._offsets

    @property
    def n_faces(self) -> int:
        if self._offsets is None:
            return len(self.indices) // self.size
        return len(self._offsets) - 1

    @property
    def sizes(self) -> np.ndarray:
        """(m,) int64: the number of vertices of each face."""
        return np.diff(self.offsets)

    def face(self, f: int) -> np.ndarray:
        """The vertex indices of face ``f``."""
        return self.indices[self.offsets[f] : self.offsets[f + 1]]

    def as_array(self) -> np.ndarray:
        """(m, k) int64 view of the faces; only when every face has the same size ``k``."""
        if not self.size:
            raise ValueError("faces have mixed sizes; there is no (m, k) array of them")
        return self.indices.reshape(-1, self.size)

    def to_list(self) -> list[list[int]]:
        """The faces as a list of lists of vertex indices."""
        return [self.face(f).tolist() for f in range(self.n_faces)]

    def select(self, keep: np.ndarray) -> "Polygons":
        """The faces where the (m,) bool mask ``keep`` is True, in their order."""
        keep = np.asarray(keep, dtype=bool)
        if self.size:
            return _from_array(self.as_array()[keep])
        sizes = self.sizes[keep]
        offsets = np.zeros(len(sizes) + 1, dtype=np.int64)
        np.cumsum(sizes, out=offsets[1:])
        corner_keep = np.repeat(keep, self.sizes)
        return Polygons(offsets, self.indices[corner_keep], _common_size(sizes))

    def edges(self) -> np.ndarray:
        """(sum k, 2) int64: the directed boundary edges (a, b) of every face, face by face."""
        nxt = np.arange(1, len(self.indices) + 1, dtype=np.int64)
        nxt[self.offsets[1:] - 1] = self.offsets[:-1]
        return np.stack([self.indices, self.indices[nxt]], axis=1)


def repeats_a_vertex(polygons: Polygons) -> np.ndarray:
    """(m,) bool: True for faces that list some vertex more than once (the paper's faces are
    "terns of non-repeated indices"; such faces are dropped by the estimators)."""
    P = polygons
    if P.size == 3:
        F = P.as_array()
        return (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    face = np.repeat(np.arange(P.n_faces), P.sizes)
    order = np.lexsort((P.indices, face))
    same = (np.diff(face[order]) == 0) & (np.diff(P.indices[order]) == 0)
    out = np.zeros(P.n_faces, dtype=bool)
    out[face[order][1:][same]] = True
    return out


def undirected_edges(polygons: Polygons, *, return_counts: bool = False):
    """The mesh's edges — sides of faces, not polygon diagonals — each once, as ``(a, b)`` with
    ``a < b``, sorted; faces repeating a vertex are ignored.

    Returns
    -------
    edges : (e, 2) int64
    counts : (e,) int64, with ``return_counts``
        The number of faces having each edge as a side: 1 on the boundary, 2 inside a manifold,
        3 or more at a non-manifold edge.
    """
    P = polygons
    e = P.edges()[np.repeat(~repeats_a_vertex(P), P.sizes)]
    a, b = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    n = np.int64(b.max() + 1) if len(b) else np.int64(1)
    key, counts = np.unique(a * n + b, return_counts=True)
    edges = np.stack([key // n, key % n], axis=1)
    return (edges, counts) if return_counts else edges


def referenced_vertices(polygons: Polygons, n_vertices: int, keep: np.ndarray | None = None) -> np.ndarray:
    """(n,) bool: True for vertices that some face (some face where ``keep`` is True) refers to."""
    out = np.zeros(n_vertices, dtype=bool)
    indices = polygons.indices if keep is None else polygons.indices[np.repeat(keep, polygons.sizes)]
    out[indices] = True
    return out


def _common_size(sizes: np.ndarray) -> int:
    if len(sizes) and (sizes == sizes[0]).all():
        return int(sizes[0])
    return 0


def _from_array(faces: np.ndarray) -> Polygons:
    k = faces.shape[1]
    indices = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1)
    return Polygons(None, indices, k)


@njit(cache=True)
def _count_non_finite(values):
    """The number of NaN or infinite entries of a 1-d float64 array, in one pass (serial: it
    runs at memory speed, and waking a second thread would cost more)."""
    bad = 0
    for i in range(values.shape[0]):
        x = values[i]
        if x - x != 0.0:  # NaN and infinities; 0 for every finite x
            bad += 1
    return bad


@njit(cache=True)
def _index_range(indices):
    """``(min, max)`` of a non-empty 1-d int64 array in one pass."""
    lo = indices[0]
    hi = indices[0]
    for c in range(indices.shape[0]):
        x = indices[c]
        lo = min(lo, x)
        hi = max(hi, x)
    return lo, hi


def as_vertices(vertices, name: str = "vertices") -> np.ndarray:
    """Validate vertex coordinates and return them as a C-contiguous (n, 3) float64 array.

    Parameters
    ----------
    vertices : (n, 3) array-like of real numbers
        Any real dtype; float32 is accepted but limits the accuracy of the result to float32's
        (about 1e-7 relative to the coordinates, so curvatures of fine meshes far from the origin
        lose digits).

    Raises
    ------
    MeshError
        If the array is not (n, 3), not real-valued, empty, or holds NaN or infinite values.
    """
    try:
        v = np.asarray(vertices)
    except (TypeError, ValueError) as exc:
        raise MeshError(f"{name} cannot be read as an (n, 3) array: {exc}") from None
    if v.dtype == object or not (np.issubdtype(v.dtype, np.floating) or np.issubdtype(v.dtype, np.integer)):
        raise MeshError(f"{name} must hold real numbers, got dtype {v.dtype}")
    if v.ndim != 2 or v.shape[1] != 3:
        raise MeshError(f"{name} must be an (n, 3) array, got shape {v.shape}")
    if v.shape[0] == 0:
        raise MeshError(f"{name} is empty")
    v = np.ascontiguousarray(v, dtype=np.float64)
    if _count_non_finite(v.reshape(-1)):
        bad = int(np.flatnonzero(~np.isfinite(v).all(axis=1))[0])
        count = int((~np.isfinite(v).all(axis=1)).sum())
        raise MeshError(
            f"{name} has {count} row(s) with NaN or infinite coordinates, the first is vertex {bad}: {v[bad].tolist()}"
        )
    return v


def as_polygons(faces, n_vertices: int, name: str = "faces") -> Polygons:
    """Validate faces and return them as `Polygons`.

    Parameters
    ----------
    faces : (m, k) integer array-like, or a sequence of sequences of integers
        Triangles as an (m, 3) array, k-gons as an (m, k) array, or mixed polygons as a sequence
        of index sequences. Every face needs at least 3 vertices. Any integer dtype is accepted.
    n_vertices : int
        The number of vertices; every index must lie in ``[0, n_vertices)``.

    Raises
    ------
    MeshError
        If there are no faces, a face has fewer than 3 vertices, an index is not an integer, or
        an index is negative or out of range (the message names the face and the index).
    """
    if isinstance(faces, Polygons):
        polys = _checked_layout(faces, name)
    else:
        polys = _parse_faces(faces, name)
    if polys.n_faces == 0:
        raise MeshError(f"{name} is empty: a mesh needs at least one face")
    idx = polys.indices
    lo, hi = (int(x) for x in _index_range(idx)) if len(idx) else (0, 0)
    if lo < 0 or hi >= n_vertices:
        corner = int(np.flatnonzero((idx < 0) | (idx >= n_vertices))[0])
        f = int(np.searchsorted(polys.offsets, corner, side="right") - 1)
        raise MeshError(
            f"face {f} refers to vertex {int(idx[corner])}, but there are {n_vertices} vertices"
            + (" (indices must not be negative)" if idx[corner] < 0 else "")
        )
    return polys


def _checked_layout(polys: Polygons, name: str) -> Polygons:
    """A `Polygons` built by hand: check the compressed-row layout itself (kernels trust it),
    returning it with int64 contiguous arrays."""
    if polys._offsets is None:  # faces of one size, as `_from_array` builds them: no offsets to check
        indices = np.asarray(polys.indices)
        k = polys.size
        if indices.ndim == 1 and np.issubdtype(indices.dtype, np.integer) and k >= 3 and len(indices) % k == 0:
            return Polygons(None, np.ascontiguousarray(indices, dtype=np.int64), k)
    offsets = np.asarray(polys.offsets)
    indices = np.asarray(polys.indices)
    if offsets.ndim != 1 or not len(offsets) or not np.issubdtype(offsets.dtype, np.integer):
        raise MeshError(f"{name}: Polygons.offsets must be a non-empty 1-d integer array")
    if indices.ndim != 1 or not (np.issubdtype(indices.dtype, np.integer) or indices.size == 0):
        raise MeshError(f"{name}: Polygons.indices must be a 1-d integer array")
    if offsets[0] != 0 or offsets[-1] != len(indices):
        raise MeshError(f"{name}: Polygons.offsets must run from 0 to len(indices) = {len(indices)}")
    sizes = np.diff(offsets)
    if (sizes < 3).any():
        f = int(np.flatnonzero(sizes < 3)[0])
        raise MeshError(f"face {f} has {int(sizes[f])} vertices; a face needs at least 3")
    if polys.size != _common_size(sizes):
        raise MeshError(f"{name}: Polygons.size is {polys.size}, but the faces' sizes say {_common_size(sizes)}")
    return Polygons(
        np.ascontiguousarray(offsets, dtype=np.int64), np.ascontiguousarray(indices, dtype=np.int64), polys.size
    )


def _parse_faces(faces, name: str) -> Polygons:
    if isinstance(faces, np.ndarray) and faces.dtype != object:
        arr = faces
    else:
        try:
            arr = np.asarray(faces)
        except ValueError:  # ragged: numpy refuses to build a rectangular array
            arr = None
        if arr is not None and arr.dtype == object:
            arr = None
        if arr is None:
            return _parse_ragged(faces, name)
    if arr.size == 0 and arr.ndim <= 2:
        raise MeshError(f"{name} is empty: a mesh needs at least one face")
    if arr.ndim != 2:
        raise MeshError(f"{name} must be an (m, k) array or a sequence of index sequences, got shape {arr.shape}")
    _check_integer_array(arr, name)
    if arr.shape[0] and arr.shape[1] < 3:
        raise MeshError(f"{name} must have at least 3 vertices per face, got shape {arr.shape}")
    return _from_array(arr)


def _check_integer_array(arr: np.ndarray, name: str) -> None:
    if np.issubdtype(arr.dtype, np.integer):
        if arr.dtype == np.uint64 and arr.size and arr.max() > np.iinfo(np.int64).max:
            raise MeshError(f"{name} holds an index too large for int64")
        return
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.number):
        raise MeshError(f"{name} must hold integer vertex indices, got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.floating):
        fractional = ~np.isfinite(arr) | (arr != np.round(arr))
        if fractional.any():
            f, j = np.argwhere(fractional)[0]
            raise MeshError(
                f"{name} must hold integer vertex indices, got dtype {arr.dtype}: face {f} has {float(arr[f, j]):g}"
            )
    raise MeshError(
        f"{name} must hold integer vertex indices, got dtype {arr.dtype}"
        " (convert with faces.astype(int) if the values are whole numbers)"
    )


def _parse_ragged(faces, name: str) -> Polygons:
    try:
        items = list(faces)
    except TypeError:
        raise MeshError(f"{name} must be an (m, k) array or a sequence of index sequences") from None
    sizes = np.empty(len(items), dtype=np.int64)
    flat: list = []
    for f, face in enumerate(items):
        try:
            row = np.asarray(face)
        except ValueError:
            raise MeshError(f"face {f} is not a sequence of vertex indices") from None
        if row.ndim != 1:
            raise MeshError(f"face {f} is not a flat sequence of vertex indices")
        if row.dtype == object or not np.issubdtype(row.dtype, np.integer):
            if not (row.size and all(isinstance(x, Integral) for x in face)):
                raise MeshError(f"face {f} must hold integer vertex indices, got {list(face)[:6]}")
        if row.size < 3:
            raise MeshError(f"face {f} has {row.size} vertices; a face needs at least 3")
        sizes[f] = row.size
        flat.append(row.astype(np.int64))
    offsets = np.zeros(len(items) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    indices = np.concatenate(flat) if flat else np.zeros(0, dtype=np.int64)
    return Polygons(offsets, indices, _common_size(sizes))
