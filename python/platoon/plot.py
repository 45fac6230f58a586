"""Matplotlib figures of the results of ``platoon`` functions.

Each helper takes the result of one function (a ``platoon.Result`` or the plain dict of the
same keys), draws on a new figure (or on ``ax`` when given) and returns the ``Figure``, so that
it can be saved or shown as the caller likes::

    import platoon, platoon.plot
    fig = platoon.plot.response(platoon.simulate(n=50, t_end=200, vehicles="all"))
    fig.savefig("response.png")

matplotlib is imported when a helper is first called. The phase of ``bode`` is the ``phase``
array of ``platoon.frequency``, which is already continuous (unwrapped) in degrees.
"""

import numpy as _np

__all__ = ["response", "traces", "bode", "hinf_growth", "sweep"]


def _axes(ax, **figure):
    import matplotlib.pyplot as plt

    if ax is not None:
        return ax.figure, ax
    fig, ax = plt.subplots(**figure)
    return fig, ax


def _require(result, keys, what):
    missing = [k for k in keys if k not in result]
    if missing:
        raise ValueError(f"result is invalid: {what} needs the keys {', '.join(keys)} "
                         f"(missing {', '.join(missing)})")


def response(result, quantity="e", ax=None, cmap="RdBu_r"):
    """A space-time map of one quantity of ``platoon.simulate`` (vehicle against time), the
    colour scale symmetric about 0. The result must hold ``t``, ``vehicles`` and ``quantity``."""
    _require(result, ("t", "vehicles", quantity), "response")
    t = _np.asarray(result["t"])
    vehicles = _np.asarray(result["vehicles"])
    values = _np.asarray(result[quantity])
    fig, ax = _axes(ax, figsize=(7, 4))
    bound = float(_np.nanmax(_np.abs(values))) if values.size else 1.0
    image = ax.pcolormesh(t, vehicles, values.T, shading="nearest", cmap=cmap,
                          vmin=-bound, vmax=bound)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("vehicle")
    fig.colorbar(image, ax=ax, label=f"{quantity} [m]" if quantity in "exg" else quantity)
    return fig


def traces(result, quantity="e", vehicles=None, ax=None):
    """Time traces of ``quantity`` for the chosen vehicles (all of the result's by default)."""
    _require(result, ("t", "vehicles", quantity), "traces")
    have = list(_np.asarray(result["vehicles"]).tolist())
    chosen = have if vehicles is None else list(vehicles)
    fig, ax = _axes(ax, figsize=(7, 3.5))
    values = _np.asarray(result[quantity])
    for i in chosen:
        if i not in have:
            raise ValueError(f"vehicles = {i} is invalid: the result has vehicles {have[:8]}"
                             f"{'...' if len(have) > 8 else ''}")
        ax.plot(result["t"], values[:, have.index(i)], label=f"vehicle {i}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel(quantity)
    ax.legend()
    return fig


def bode(result):
    """Magnitude (log-log) and phase [deg] of every vehicle of ``platoon.frequency``."""
    _require(result, ("omega", "vehicles", "mag", "phase"), "bode")
    import matplotlib.pyplot as plt

    fig, (mag, phase) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    omega = _np.asarray(result["omega"])
    for j, i in enumerate(_np.asarray(result["vehicles"]).tolist()):
        mag.loglog(omega, _np.asarray(result["mag"])[:, j], label=f"vehicle {i}")
        phase.semilogx(omega, _np.asarray(result["phase"])[:, j])
    mag.set_ylabel("|G(j w)|")
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("w [rad/s]")
    mag.legend()
    return fig


def hinf_growth(result, ax=None):
    """||G||_inf against N of ``platoon.frequency(n_list=...)``, log scale, with the growth
    class in the title."""
    _require(result, ("points", "growth"), "hinf_growth")
    points = [p for p in result["points"] if p.get("hinf_norm") is not None]
    fig, ax = _axes(ax, figsize=(6, 3.5))
    ax.semilogy([p["n"] for p in points], [p["hinf_norm"] for p in points], "o-")
    ax.set_xlabel("N")
    ax.set_ylabel("||G||_inf")
    ax.set_title(f"growth: {result['growth'].get('class')}")
    return fig


def sweep(result, x, y, ax=None):
    """Column ``y`` against column ``x`` of ``platoon.sweep`` (one array per CSV column)."""
    _require(result, (x, y), "sweep")
    fig, ax = _axes(ax, figsize=(6, 3.5))
    ax.plot(_np.asarray(result[x], dtype=float), _np.asarray(result[y], dtype=float), "o-")
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    return fig
