"""platoon: vehicular platoons with different position and velocity asymmetries.

After I. Herman, D. Martinec, J. J. P. Veerman, *Transients of platoons with asymmetric and
different Laplacians*, Systems & Control Letters (2016).

Every command of the ``platoon`` command line is a function of this module, with the command's
options as keyword arguments ('_' for '-') and the dict that ``platoon <command> --json`` prints
as its result, array data included as numpy arrays, in a Result (platoon.results: a dict
with attribute access, to_pandas() and to_xarray())::

    import platoon
    r = platoon.simulate(n=20, t_end=40, rho_v=0.42, vehicles=[1, 20], quantities="e,x")
    r["status"], r["t"].shape, r["e"].shape      # 'completed', (41,), (41, 2)
    r.status, r.vehicles, r.vehicle(20)["e"]     # column of vehicle 20, by its index
    r.to_pandas()                                # columns time, vehicle, e, x

Per-vehicle parameters (friction, gx, gv, rho_x, rho_v) take an array of one value per
follower, e.g. ``gx=np.array([6.0, 6.2, 6.4])`` with ``n=3``.
"""

import inspect as _inspect
import textwrap as _textwrap

from . import _core
from . import _progress
from .results import Record, Result, ResultList
from .results import wrap as _result
from ._state_space import StateSpace

__all__ = list(_core._options) + ["Result", "ResultList", "Record", "StateSpace"]

#: The version, CMake's project version (as ``platoon --version`` prints it).
__version__ = _core.__version__


def _default(kind, text):
    """The option's default as a Python value (None where the command has none)."""
    if kind == "flag":
        return False
    if text in ("", "none"):
        return None
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    return text


def _wrap(doc, width=96):
    """The docstring with long lines folded, continuation lines indented under their item."""
    lines = []
    for line in doc.splitlines():
        indent = len(line) - len(line.lstrip())
        hanging = " " * (indent + 4 if indent else 0)
        lines.extend(_textwrap.wrap(line, width, subsequent_indent=hanging,
                                    break_on_hyphens=False) or [""])
    return "\n".join(lines)


_RESULT_DOC = (
    "\nThe dict is a platoon.Result: its keys are attributes too (r.status), vehicle(k) reads "
    "vehicle k's columns through the vehicles array (leader 0, followers 1..N), to_pandas() "
    "gives a tidy DataFrame and to_xarray() a Dataset with units (docs/python.md).\n")


def _command(name):
    implementation = getattr(_core, name)
    options = _core._options[name]

    def command(**options):
        return _result(name, implementation(**options))

    if name in _progress.COMMANDS:
        def command(progress=None, **options):
            callback, bar = _progress.resolve(name, progress)
            try:
                return _result(name, implementation(progress=callback, **options))
            finally:
                if bar is not None:
                    bar.close()

    command.__name__ = command.__qualname__ = name
    command.__module__ = __name__
    # The first line, "name(**options) -> ...", is the signature, which help() shows anyway.
    command.__doc__ = _wrap(implementation.__doc__.split("\n", 2)[2] + _RESULT_DOC)
    command.__signature__ = _inspect.Signature(
        [
            _inspect.Parameter(option, _inspect.Parameter.KEYWORD_ONLY,
                               default=_default(kind, default))
            for option, _group, _help, kind, default in options
        ]
        + ([_inspect.Parameter("leader", _inspect.Parameter.KEYWORD_ONLY, default=None)]
           if any(o[0] == "leader_positions" for o in options) else [])
        + ([_inspect.Parameter("progress", _inspect.Parameter.KEYWORD_ONLY, default=None)]
           if name in _progress.COMMANDS else [])
    )
    if any(o[0] == "leader_positions" for o in options):
        command.__doc__ += "\n\n" + _wrap(
            "leader: a pair (t, x) of equal-length sequences, the leader's positions [m] at the "
            "sample times [s], through a natural cubic spline (scenario positions; "
            "docs/inputs.md). leader_velocity also takes a pair (t, v): the piecewise-linear "
            "velocity through the samples (scenario profile).")
    if name in _progress.COMMANDS:
        command.__doc__ += "\n\n" + _wrap(
            "progress: a callable progress(done, total, message), called on this thread (points "
            "of a sweep, seconds of simulated time), at most every 50 ms and once at the end; an "
            "exception it raises stops the run and propagates. None (default): "
            + ("a tqdm bar when tqdm is importable. " if _progress.COMMANDS[name] else "nothing. ")
            + "True: a tqdm bar. False: nothing.")
    return command


for _name in _core._options:
    globals()[_name] = _command(_name)
del _name


def _state_space_command():
    from . import _state_space as _module
    implementation = _core.state_space

    def state_space(**options):
        return _module.make(implementation(**options))

    state_space.__module__ = __name__

    # The core's "Returns" paragraph describes its raw dict; this function returns its matrices.
    body = implementation.__doc__.split("\n", 2)[2]
    head, _, rest = body.partition("\nReturns ")
    body = head + "\nReturns " + _module.RETURNS + "\n\n" + rest.partition("\n\n")[2]
    state_space.__doc__ = _module.__doc__ + "\n" + _wrap(body)
    state_space.__signature__ = _inspect.Signature(
        [
            _inspect.Parameter(option, _inspect.Parameter.KEYWORD_ONLY,
                               default=_default(kind, default))
            for option, _group, _help, kind, default in _core._state_space_options
        ]
    )
    return state_space


state_space = _state_space_command()
__all__.append("state_space")


def sampled_disturbance(vehicle, t, d):
    """The disturbance option's text for a force on `vehicle` through the samples (t_k, d_k)
    [s], [m/s^2]: piecewise linear on [t_0, t_K), 0 outside (docs/inputs.md). Any lists,
    tuples, ranges or numpy arrays of equal length; pass it as ``disturbance=`` (a list of them
    for several, which add)::

        platoon.simulate(n=20, disturbance=platoon.sampled_disturbance(5, t, d))
    """
    import numpy as _np

    t = _np.asarray(t, dtype=float).ravel()
    d = _np.asarray(d, dtype=float).ravel()
    if t.shape != d.shape:
        raise ValueError(f"disturbance = samples is invalid: t and d must have the same length "
                         f"(here {t.size} and {d.size})")
    return f"samples:{int(vehicle)}:" + ",".join(f"{a!r}/{b!r}" for a, b in zip(t.tolist(), d.tolist()))


__all__.append("sampled_disturbance")
