"""whirl — rotor–stator rub simulation from Python.

The same operations as the ``whirl`` command, on models loaded from files or
TOML text, with numpy arrays and plain dicts as results::

    import whirl
    m = whirl.load("examples/sweeps/jeffcott_ring.toml")
    r = whirl.simulate(m.set("speed.rpm", 1500.0))
    r["channels"]["rotor.n2.y"]            # numpy array
    table = whirl.sweep(m, [("speed.rpm", [800.0, 1200.0, 1600.0])],
                        discard_revs=50, record_revs=10)

Every error is a :class:`WhirlError`: :class:`InputError` for models, fields
and arguments, :class:`SolveError` for analyses. Long runs release the GIL and
stop on Ctrl-C (``KeyboardInterrupt``). Distributed sweeps on Dask are in
:mod:`whirl.distributed`.
"""

from ._whirl import (  # noqa: F401
    InputError,
    Model,
    SolveError,
    WhirlError,
    __version__,
    branch,
    campbell,
    merge,
    modal,
    unbalance,
    simulate,
    sweep,
)


def load(path):
    """Read, parse and validate a model file (with its includes)."""
    return Model.load(str(path))


def loads(text):
    """Parse and validate a model from TOML text (no includes)."""
    return Model.loads(text)


def grid(axes):
    """The ``params`` of :func:`sweep` from a dict ``{path: values}`` (first
    key fastest), e.g. ``grid({"speed.rpm": np.linspace(500, 2000, 31)})``."""
    return [(str(k), [float(v) for v in vals]) for k, vals in axes.items()]


__all__ = [
    "InputError",
    "Model",
    "SolveError",
    "WhirlError",
    "branch",
    "campbell",
    "grid",
    "load",
    "loads",
    "merge",
    "modal",
    "simulate",
    "sweep",
    "unbalance",
]
