"""The methods by name: which module and function estimate each, imported on first use (so that
``import curvtensor`` compiles nothing it is not asked for)."""

from __future__ import annotations

import importlib
import inspect

__all__ = ["METHODS", "lookup", "resolve_options"]

#: Estimators by name: ``"module:function"`` in `curvtensor.estimators`.
METHODS = {
    "taubin": "taubin:estimate",
    "taubin-lsq": "taubin_lsq:estimate",
    "chen-schmitt": "chen_schmitt:estimate",
    "rusinkiewicz": "rusinkiewicz:estimate",
    "quadric": "quadric:estimate",
    "jet": "quadric:estimate_jet",
    "meyer": "meyer:estimate",
    "corrected": "corrected:estimate",
}


def lookup(name):
    """The ``estimate(vertices, polygons, normals, **options)`` function of method ``name``.

    Raises
    ------
    ValueError
        When ``name`` is not a string naming one of `METHODS`.
    """
    if not isinstance(name, str) or name not in METHODS:
        raise ValueError(f"method must be one of {sorted(METHODS)}, got {name!r}")
    module, function = METHODS[name].split(":")
    return getattr(importlib.import_module(f".{module}", __package__), function)


def resolve_options(name, options=None) -> dict:
    """Every option of method ``name``: its defaults, overridden by ``options``.

    Two option sets give the same estimate exactly when their resolved dicts are equal
    (``{"rings": 2}`` written out is the default of ``quadric``); an option whose default is
    ``None`` (``corrected``'s ``radius``: chosen from the mesh) stays ``None``.

    Parameters
    ----------
    name : str
        One of `METHODS`.
    options : dict, optional
        Keyword options of the method's ``estimate``.

    Returns
    -------
    dict
        Option name to value, sorted by name.

    Raises
    ------
    ValueError
        For an unknown method, or an option the method does not take (naming it and the ones
        it takes).
    """
    estimate = lookup(name)
    accepted = {p.name: p.default for p in inspect.signature(estimate).parameters.values() if p.kind == p.KEYWORD_ONLY}
    options = dict(options or {})
    unknown = sorted(set(options) - set(accepted))
    if unknown:
        takes = f"it takes {', '.join(accepted)}" if accepted else "it takes none"
        raise ValueError(f"method {name!r} has no option {', '.join(map(repr, unknown))}; {takes}")
    return dict(sorted({**accepted, **options}.items()))
