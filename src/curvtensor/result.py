"""The result of a curvature estimate: a frozen record of per-vertex arrays.

Conventions (decided once, see ``docs/conventions.md``):

* **sign**: curvature is positive where the surface bends away from its normal. With faces
  counter-clockwise seen from outside (outward normals) a sphere of radius ``r`` has
  ``k1 = k2 = +1/r``; reversing the faces' orientation flips the normals and every sign.
  This is the negative of the paper's kappa (``x'' = kappa N``).
* **order**: ``k1 >= k2`` by value (not by magnitude).
* **units**: ``k1, k2, mean, curvedness`` in 1/length, ``gaussian`` in 1/length^2, pointwise
  (not integrated over an area); ``shape_index`` is dimensionless.
* **frames**: ``d1, d2`` unit, orthogonal to each other and to the normal, ``d1 x d2 = N``.
  A principal direction is a line, so the sign of ``d1`` carries no meaning.
* **dtypes**: float64 arrays, ``valid`` bool, ``reason`` uint8.
* **undefined values**: NaN, with ``valid`` False and ``reason`` saying why.
"""

from __future__ import annotations

import enum
from dataclasses import InitVar, dataclass, field

import numpy as np
from numba import njit

__all__ = ["Curvature", "Reason", "SCALARS", "SIGNED", "VECTORS", "COMPONENTS", "tensor_from_principal"]

#: The per-vertex scalar fields and their units: the one naming of fields that files, other
#: libraries' objects, pictures and the viewer all use (see `Curvature.as_dict`).
SCALARS = {
    "k1": "1/length",
    "k2": "1/length",
    "mean": "1/length",
    "gaussian": "1/length²",
    "shape_index": "dimensionless",
    "curvedness": "1/length",
}
#: Scalar fields with a sign (a diverging colour map centred at 0 shows them).
SIGNED = ("k1", "k2", "mean", "gaussian", "shape_index")
#: The (n, 3) per-vertex vectors.
VECTORS = ("normals", "d1", "d2")
#: Names of the vectors' components where a format holds scalars only (PLY, CSV).
COMPONENTS = {"normals": ("nx", "ny", "nz"), "d1": ("d1x", "d1y", "d1z"), "d2": ("d2x", "d2y", "d2z")}


class Reason(enum.IntEnum):
    """Why a vertex has no estimate (``Curvature.reason``); 0 means it has one.

    ====================  ====  =====================================================================
    name                  code  meaning
    ====================  ====  =====================================================================
    VALID                 0     the vertex has an estimate
    UNREFERENCED          1     no face refers to the vertex (after dropping faces that repeat a vertex)
    NO_NORMAL             2     its incident faces have no area, or their weighted normals cancel
    NO_NEIGHBOURS         3     every neighbour coincides with it or lies on its normal line
    UNDEFINED             4     the method cannot estimate there for another reason (see its docs)
    NON_MANIFOLD          5     it is an end of an edge shared by 3 or more faces: the sheets meeting
                                there have no one tangent plane
    INCONSISTENT          6     it lies on an edge whose two faces disagree in orientation, so its
                                normal averages opposite sides (``curvature(..., orient=True)`` fixes it)
    BOUNDARY              7     it lies on the boundary, where the method has no estimate (``meyer``)
    DEGENERATE            8     its neighbourhood is too degenerate for the method: the fit's system is
                                singular or ill-conditioned, its faces are slivers whose angles are
                                round-off (``meyer``), or the value overflowed; see
                                ``docs/robustness.md``
    ====================  ====  =====================================================================

    Codes 1-4, 7 and 8 come from the estimator (values NaN there); 5-6 from the topology check
    (`curvtensor.mesh.topology.check`), set only where the estimator gave a value, which is then
    replaced by NaN. See ``docs/robustness.md``.
    """

    VALID = 0
    UNREFERENCED = 1
    NO_NORMAL = 2
    NO_NEIGHBOURS = 3
    UNDEFINED = 4
    NON_MANIFOLD = 5
    INCONSISTENT = 6
    BOUNDARY = 7
    DEGENERATE = 8


@dataclass(frozen=True, eq=False)
class Curvature:
    """Per-vertex curvature of a mesh; row ``i`` of every array is vertex ``i`` of the input.

    Attributes
    ----------
    normals : (n, 3) float64
        Unit vertex normals used by the estimate (NaN where undefined).
    k1, k2 : (n,) float64
        Principal curvatures in 1/length, ``k1 >= k2``; positive where the surface bends away
        from the normal (unit sphere, outward normals: ``k1 = k2 = 1``).
    d1, d2 : (n, 3) float64
        Unit principal directions, ``d1 x d2 = normals``; NaN where undefined (and for methods
        that estimate no directions).
    tensor : (n, 3, 3) float64
        The paper's matrix ``M`` of equation (2), symmetric, the normal a null vector, tangent
        eigenvalues ``m1, m2`` with ``k1 = 3 m1 - m2`` and ``k2 = 3 m2 - m1``; same sign as ``k1,
        k2``. Not stored by the estimate: computed on first access from ``k1, k2, d1, d2`` by
        equations (3)-(4), ``M = (3/8 k1 + 1/8 k2) d1 d1^t + (1/8 k1 + 3/8 k2) d2 d2^t``
        (`tensor_from_principal`), then kept (read-only like the
        other fields). For ``taubin`` this is its estimated ``M~`` to round-off (``M~`` is
        ``m1 d1 d1^t + m2 d2 d2^t`` exactly, with ``d1, d2`` its tangent eigenvectors); for the
        other methods the matrix their estimate implies. NaN where ``k1, k2, d1`` or ``d2`` is
        NaN. A matrix passed as ``tensor`` (an ``.npz`` of an earlier version that stored one) is
        kept as given; ``None`` (the default) means "computed on first access".

    A method that estimates no directions (``meyer``) gives ``d1``, ``d2`` and so ``tensor`` of
    NaN at every vertex, valid or not: every field has the same shape whatever the method, and a
    missing value is NaN as everywhere else.
    valid : (n,) bool
        False where nothing could be estimated; every value there is NaN.
    reason : (n,) uint8
        A `Reason` code per vertex, 0 where valid.
    method : str
        The estimator that produced the result.
    flags : dict of str to (n,) bool
        Per-vertex notes of the method on values it did give (empty for ``taubin``):
        ``fallback`` (``taubin-lsq``, ``chen-schmitt``: equation (5) used where the directions were
        degenerate),
        ``reduced`` (``quadric``, ``jet``: a lower-degree fit), ``clamped`` (``meyer``:
        ``H^2 < K``, so ``k1 = k2 = H``).
    """

    normals: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    d1: np.ndarray
    d2: np.ndarray
    valid: np.ndarray
    reason: np.ndarray
    method: str = "taubin"
    flags: dict = field(default_factory=dict)
    # keyword-only, optional: `tensor` (below) is computed on first access unless given
    tensor: InitVar[np.ndarray | None] = field(default=None, kw_only=True)
    _tensor: np.ndarray | None = field(default=None, init=False, repr=False)

    def __post_init__(self, tensor):
        # Read-only views: the record cannot be written through, and arrays the caller passed in
        # stay writable (their data are shared, not copied).
        for name in ("normals", "k1", "k2", "d1", "d2", "valid", "reason"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "flags", {key: _frozen(value) for key, value in self.flags.items()})
        object.__setattr__(self, "_tensor", None if tensor is None else _frozen(np.asarray(tensor, dtype=np.float64)))

    def _computed_tensor(self) -> np.ndarray:
        """(n, 3, 3) float64: the paper's matrix ``M`` from ``k1, k2, d1, d2`` (see the class's
        attributes), computed on first access and kept, read-only."""
        if self._tensor is None:
            object.__setattr__(self, "_tensor", _frozen(tensor_from_principal(self.k1, self.k2, self.d1, self.d2)))
        return self._tensor

    def __len__(self) -> int:
        return len(self.k1)

    def __repr__(self) -> str:
        n, bad = len(self), int((~self.valid).sum())
        return f"Curvature(method={self.method!r}, vertices={n}, invalid={bad})"

    @property
    def mean(self) -> np.ndarray:
        """(n,) float64: mean curvature ``(k1 + k2) / 2`` in 1/length (unit sphere: 1)."""
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian(self) -> np.ndarray:
        """(n,) float64: Gaussian curvature ``k1 k2`` in 1/length^2, independent of orientation."""
        return self.k1 * self.k2

    @property
    def shape_index(self) -> np.ndarray:
        """(n,) float64: Koenderink's shape index ``S = (2/pi) arctan((k1 + k2) / (k1 - k2))``.

        In [-1, 1] and scale invariant. With this library's sign (outward normals) a convex cap
        (sphere) has ``S = +1``, a ridge (cylinder) ``+1/2``, a symmetric saddle ``0``, a rut
        ``-1/2`` and a cup ``-1``; reversing the orientation negates it. This is the sign of
        Koenderink & van Doorn (1992) with the normal pointing out of convex regions (some
        authors use the opposite). NaN at planar points (``k1 = k2 = 0``), where it is undefined.

        J. J. Koenderink and A. J. van Doorn, "Surface shape and curvature scales", Image and
        Vision Computing 10(8), 1992, doi:10.1016/0262-8856(92)90076-F.
        """
        s = (2.0 / np.pi) * np.arctan2(self.k1 + self.k2, self.k1 - self.k2)
        return np.where((self.k1 == 0.0) & (self.k2 == 0.0), np.nan, s)

    @property
    def curvedness(self) -> np.ndarray:
        """(n,) float64: Koenderink's curvedness ``sqrt((k1^2 + k2^2) / 2)`` in 1/length, >= 0."""
        return np.sqrt(0.5 * (self.k1**2 + self.k2**2))

    def as_dict(self, *, tensor: bool = True, split: bool = False) -> dict[str, np.ndarray]:
        """Every per-vertex array by name, in one order: ``normals k1 k2 d1 d2 mean gaussian
        shape_index curvedness valid reason`` and, with ``tensor``, ``tensor``.

        Parameters
        ----------
        tensor : bool
            Include ``tensor`` (n, 3, 3).
        split : bool
            Vectors as their components named by `COMPONENTS` (``nx ny nz d1x ... d2z``), for
            formats that hold scalars only.

        Returns
        -------
        dict of str to array
            float64 values, ``valid`` (n,) bool, ``reason`` (n,) uint8.
        """
        out = {}
        for name in ("normals", "k1", "k2", "d1", "d2", *list(SCALARS)[2:], "valid", "reason"):
            value = getattr(self, name)
            if split and name in COMPONENTS:
                out.update({c: value[:, i] for i, c in enumerate(COMPONENTS[name])})
            else:
                out[name] = value
        if tensor:
            out["tensor"] = self.tensor
        return out


# ``tensor`` is the constructor's keyword (an `InitVar`) and, on the record, this property.
Curvature.tensor = property(Curvature._computed_tensor, doc=Curvature._computed_tensor.__doc__)


def _frozen(value):
    if not isinstance(value, np.ndarray):
        return value
    view = value.view()
    view.flags.writeable = False
    return view


def tensor_from_principal(k1: np.ndarray, k2: np.ndarray, d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """The paper's matrix ``M`` (equation (2)) from principal curvatures and directions.

    Parameters
    ----------
    k1, k2 : (n,) float64
        Principal curvatures, library sign.
    d1, d2 : (n, 3) float64
        Unit principal directions.

    Returns
    -------
    (n, 3, 3) float64
        ``(3/8 k1 + 1/8 k2) d1 d1^t + (1/8 k1 + 3/8 k2) d2 d2^t`` (equations (3)-(4) of Taubin
        1995); entry ``(r, c)`` for ``r <= c`` is ``m1 d1_r d1_c + m2 d2_r d2_c`` and the lower
        triangle mirrors it (symmetric to the last bit); NaN where any input is NaN.
    """
    k1, k2 = np.ascontiguousarray(k1, dtype=np.float64), np.ascontiguousarray(k2, dtype=np.float64)
    d1, d2 = np.ascontiguousarray(d1, dtype=np.float64), np.ascontiguousarray(d2, dtype=np.float64)
    out = np.empty((len(k1), 3, 3))
    _tensors(k1, k2, d1, d2, out)
    return out


@njit(cache=True)
def _tensors(k1, k2, d1, d2, out):
    # one pass, no temporaries: 8x numpy's broadcast products at 1M vertices
    for i in range(k1.shape[0]):
        m1 = 0.375 * k1[i] + 0.125 * k2[i]
        m2 = 0.125 * k1[i] + 0.375 * k2[i]
        for r in range(3):
            a, b = m1 * d1[i, r], m2 * d2[i, r]
            for c in range(r, 3):  # the upper triangle, mirrored: symmetric to the last bit
                out[i, r, c] = out[i, c, r] = a * d1[i, c] + b * d2[i, c]
