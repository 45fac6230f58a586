"""platoon: vehicular platoons with different position and velocity asymmetries.

After I. Herman, D. Martinec, J. J. P. Veerman, *Transients of platoons with asymmetric and
different Laplacians*, Systems & Control Letters (2016).

Every command of the ``platoon`` command line is a function of this module, with the command's
options as keyword arguments ('_' for '-') and the dict that ``platoon <command> --json`` prints
as its result, array data included as numpy arrays::

    import platoon
    r = platoon.simulate(n=20, t_end=40, rho_v=0.42, vehicles=[1, 20], quantities="e,x")
    r["status"], r["t"].shape, r["e"].shape      # 'completed', (41,), (41, 2)

Per-vehicle parameters (friction, gx, gv, rho_x, rho_v) take an array of one value per
follower, e.g. ``gx=np.array([6.0, 6.2, 6.4])`` with ``n=3``.
"""

import inspect as _inspect
import textwrap as _textwrap

from . import _core
from . import _progress

__all__ = list(_core._options)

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


def _command(name):
    implementation = getattr(_core, name)
    options = _core._options[name]

    def command(**options):
        return implementation(**options)

    if name in _progress.COMMANDS:
        def command(progress=None, **options):
            callback, bar = _progress.resolve(name, progress)
            try:
                return implementation(progress=callback, **options)
            finally:
                if bar is not None:
                    bar.close()

    command.__name__ = command.__qualname__ = name
    command.__module__ = __name__
    # The first line, "name(**options) -> ...", is the signature, which help() shows anyway.
    command.__doc__ = _wrap(implementation.__doc__.split("\n", 2)[2])
    command.__signature__ = _inspect.Signature(
        [
            _inspect.Parameter(option, _inspect.Parameter.KEYWORD_ONLY,
                               default=_default(kind, default))
            for option, _group, _help, kind, default in options
        ]
        + ([_inspect.Parameter("progress", _inspect.Parameter.KEYWORD_ONLY, default=None)]
           if name in _progress.COMMANDS else [])
    )
    if name in _progress.COMMANDS:
        command.__doc__ += "\n\n" + _wrap(
            "progress: a callable progress(done, total, message), called on this thread (points "
            "of a sweep, seconds of simulated time), at most every 50 ms and once at the end; an "
            "exception it raises stops the run and propagates. None (default): "
            + ("a tqdm bar when tqdm is importable. " if _progress.COMMANDS[name] else "nothing. ")
            + "True: a tqdm bar. False: nothing.")
    return command


for _name in __all__:
    globals()[_name] = _command(_name)
del _name
