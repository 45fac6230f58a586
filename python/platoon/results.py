"""Result objects: what every function of the module returns.

A result is the dict that ``platoon <command> --json`` prints, with the numpy arrays the
function adds, and more:

* mapping access with the JSON's keys, unchanged (``r["status"]``, ``dict(r)``, ``"e" in r``):
  a result *is* a ``dict`` (a subclass), so code written for plain dicts keeps working;
* attribute access to the same keys (``r.t``, ``r.e``, ``r.status``, ``r.hinf_norm``), nested
  dicts too (``r.parameters.n``);
* a repr that names the command, its status and the shapes of its arrays;
* ``to_pandas()``: a tidy ``DataFrame``; ``to_xarray()``: a ``Dataset`` with ``time`` or
  ``omega`` and ``vehicle`` coordinates and units in the attributes;
* ``vehicle(k)``: the columns of vehicle k, found through the ``vehicles`` array, never by
  position (simulate's columns are the chosen vehicles, frequency's the followers 1..N).

pandas and xarray are imported when first used.
"""

import numpy as _np

# The unit of every array quantity, by key (attrs["units"] in to_xarray).
UNITS = {
    "t": "s", "time": "s", "e": "m", "x": "m", "v": "m/s", "g": "m", "a": "m/s^2",
    "omega": "rad/s", "mag": "1", "phase": "deg", "phi": "rad",
    "velocity": "vehicles/s", "damping": "1/s",
}
# What each array quantity is (attrs["long_name"] in to_xarray).
LONG_NAMES = {
    "e": "spacing error z_0 - z_i", "x": "position", "v": "velocity", "t": "time",
    "g": "gap error x_{i-1} - x_i - d - h v_i", "a": "acceleration",
    "omega": "angular frequency", "mag": "|G_i(j omega)|", "phase": "arg G_i(j omega)",
    "m": "mode index", "phi": "mode phase 2 pi m / (N + 1)",
    "velocity": "phase velocity -Im(nu) / phi", "damping": "damping Re(nu)",
}
# The axis of the per-vehicle arrays: simulate's time series, frequency's Bode table.
AXES = {"time": "t", "frequency": "omega"}


def _pandas():
    import pandas
    return pandas


def _xarray():
    import xarray
    return xarray


def _wrap(value):
    """Nested dicts become Records (attribute access), lists of dicts lists of Records."""
    if type(value) is dict:
        return Record(value)
    if type(value) is list and value and type(value[0]) is dict:
        return [_wrap(item) for item in value]
    return value


class Record(dict):
    """A dict whose keys are attributes too (``r.n`` for ``r["n"]``); a dict method of the
    same name (keys, items, values, get, ...) wins over a key, which ``r[...]`` still reads."""

    __slots__ = ()

    def __init__(self, data=(), **kwargs):
        super().__init__(data, **kwargs)
        for key, value in self.items():
            wrapped = _wrap(value)
            if wrapped is not value:
                dict.__setitem__(self, key, wrapped)

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no key {name!r}; its keys are "
                f"{', '.join(map(str, self))}") from None

    def __dir__(self):
        return sorted(set(super().__dir__()) | {k for k in self if str(k).isidentifier()})


def _scalar_items(mapping, prefix=""):
    """The scalar leaves of a nested mapping as (dotted key, value), arrays and lists left out."""
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _scalar_items(value, name + ".")
        elif value is None or isinstance(value, (bool, int, float, str, _np.generic)):
            yield name, value


def _n_first(frame):
    """The column n (the size of each row's platoon) first."""
    if "n" in frame:
        frame = frame[["n"] + [c for c in frame.columns if c != "n"]]
    return frame


def _short(value):
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value)


def _columns(records):
    """The scalar values of a list of dicts as one numpy array per key (float with NaN where a
    value is None, as the sweep's columns; nested dicts as Records of arrays)."""
    keys = []
    for record in records:
        keys += [k for k in record if k not in keys]
    columns = {}
    for key in keys:
        values = [record.get(key) for record in records]
        if all(isinstance(v, dict) for v in values):
            columns[key] = Record(_columns(values))
        elif all(v is None or isinstance(v, (bool, int, float, _np.number)) for v in values) and \
                any(v is not None for v in values):
            if all(isinstance(v, (int, _np.integer)) and not isinstance(v, bool) for v in values):
                columns[key] = _np.array(values, dtype=_np.int64)
            elif all(isinstance(v, bool) for v in values):
                columns[key] = _np.array(values, dtype=bool)
            else:
                columns[key] = _np.array([_np.nan if v is None else v for v in values], float)
        elif all(v is None or isinstance(v, str) for v in values):
            columns[key] = _np.array(values, dtype=object)
    return columns


class Result(Record):
    """The result of one call of a command (see the module's docstring)."""

    __slots__ = ("_command",)

    def __init__(self, command, data):
        super().__init__(data)
        self._command = command
        # With n_list the sizes' values come as a list of dicts (points), and as arrays like a
        # sweep's columns: r.n, r.hinf_norm, ... (one entry per N, NaN where there is none).
        points = self.get("points")
        if command == "frequency" and isinstance(points, list) and "vehicles" not in self:
            for key, column in _columns(points).items():
                # Numbers only: a point's reason stays in points (the top level has its own).
                if key not in self and isinstance(column, _np.ndarray) and column.dtype != object:
                    dict.__setitem__(self, key, column)

    @property
    def command(self):
        """The command that made this result (a key "command" of the JSON wins, as r["command"])."""
        return dict.get(self, "command", self._command)

    # -- what the result holds ---------------------------------------------------------------

    def _arrays(self):
        return {k: v for k, v in self.items() if isinstance(v, _np.ndarray)}

    def _kind(self):
        if "t" in self and "vehicles" in self:
            return "time"
        if "omega" in self and "vehicles" in self and "mag" in self:
            return "frequency"
        if "m" in self and "phi" in self and "damping" in self:
            return "modes"
        if self._command == "sweep" and "total" in self:
            return "sweep"
        if isinstance(self.get("points"), list):
            return "n_list"
        return "scalars"

    def __repr__(self):
        parts = [f"command={self._command!r}"]
        for key in ("status", "stable", "n", "hinf_norm", "peak_frequency", "feasible",
                    "total", "max_abs_spacing_error"):
            if key in self and not isinstance(self[key], (dict, list, _np.ndarray)):
                parts.append(f"{key}={_short(self[key])}")
        arrays = self._arrays()
        if arrays:
            shapes = ", ".join(f"{k}{list(v.shape)}" for k, v in arrays.items())
            parts.append(f"arrays: {shapes}")
        others = [k for k in self if k not in arrays and k not in
                  ("status", "stable", "n", "hinf_norm", "peak_frequency", "feasible", "total",
                   "max_abs_spacing_error")]
        if others:
            parts.append(f"keys: {', '.join(map(str, others))}")
        return f"<platoon.Result {'; '.join(parts)}>"

    def _repr_pretty_(self, printer, cycle):
        printer.text(repr(self))

    # -- one vehicle indexing ----------------------------------------------------------------

    def column(self, vehicle):
        """The column of `vehicle` (its index in the platoon: leader 0, followers 1..N) in the
        per-vehicle arrays; ValueError when the result has no column for it."""
        if "vehicles" not in self:
            raise ValueError(f"vehicle = {vehicle} is invalid: a {self._command} result has no "
                             "per-vehicle arrays")
        hits = _np.flatnonzero(_np.asarray(self["vehicles"]) == vehicle)
        if hits.size == 0:
            raise ValueError(f"vehicle = {vehicle} is invalid: the result's vehicles are "
                             f"{_np.asarray(self['vehicles']).tolist()}")
        return int(hits[0])

    def vehicle(self, vehicle):
        """The 1-D series of `vehicle` (leader 0, followers 1..N): a dict of e/x/v/g/a
        (simulate) or mag/phase (frequency) over r.t or r.omega."""
        c = self.column(vehicle)
        return {k: self[k][:, c] for k in self._per_vehicle()}

    def _per_vehicle(self):
        """The keys of the (rows, vehicles) arrays, rows along r.t or r.omega."""
        axis = AXES.get(self._kind())
        if axis is None:
            return []
        shape = (len(self[axis]), len(self["vehicles"]))
        return [k for k, v in self.items() if isinstance(v, _np.ndarray) and v.shape == shape
                and v.ndim == 2]

    # -- pandas and xarray -------------------------------------------------------------------

    def to_pandas(self):
        """A tidy DataFrame:

        * simulate: one row per (time, vehicle), columns time, vehicle and each quantity
          asked (e, x, v, g, a);
        * frequency: one row per (omega, vehicle), columns omega, vehicle, mag, phase; with
          n_list one row per N (n, hinf_norm, log_hinf_norm, peak_frequency[, reason]);
        * waves: one row per (mode, root), columns m, phi, root, velocity, damping;
        * sweep: one row per point, one column per CSV column;
        * the others (stability, optimize, transient, reproduce): one row of the scalar
          values, nested keys joined by '.'.
        """
        pd = _pandas()
        kind = self._kind()
        if kind == "time" or kind == "frequency":
            axis, keys = AXES[kind], self._per_vehicle()
            first = self[axis]
            vehicles = _np.asarray(self["vehicles"])
            rows, columns = len(first), len(vehicles)
            data = {"time" if kind == "time" else "omega": _np.repeat(first, columns),
                    "vehicle": _np.tile(vehicles, rows)}
            for k in keys:
                data[k] = _np.asarray(self[k]).reshape(-1)
            return pd.DataFrame(data, copy=False)
        if kind == "modes":
            modes, roots = self["velocity"].shape
            return pd.DataFrame({
                "m": _np.repeat(self["m"], roots), "phi": _np.repeat(self["phi"], roots),
                "root": _np.tile(_np.arange(roots), modes),
                "velocity": self["velocity"].reshape(-1), "damping": self["damping"].reshape(-1),
            })
        if kind == "sweep":
            total = self["total"]
            return pd.DataFrame({k: v for k, v in self._arrays().items() if len(v) == total})
        if kind == "n_list":
            return _n_first(pd.DataFrame([dict(_scalar_items(p)) for p in self["points"]]))
        return pd.DataFrame([dict(_scalar_items(self))])

    def _attrs(self):
        """The scalar values (nested keys joined by '.', None as "none"): netCDF-safe attrs."""
        attrs = {"command": self._command}
        for key, value in _scalar_items(self):
            if isinstance(value, _np.generic):
                value = value.item()
            attrs[key] = int(value) if isinstance(value, bool) else (
                "none" if value is None else value)
        return attrs

    def to_xarray(self):
        """A Dataset: simulate's e/x/v/g/a over (time, vehicle), frequency's mag/phase over
        (omega, vehicle), waves' velocity/damping over (mode, root), a sweep's columns over
        point; the coordinates and variables carry units (attrs["units"]) and the scalar
        values of the result are the Dataset's attrs (nested keys joined by '.', booleans as 0/1,
        None as "none")."""
        xr = _xarray()
        kind = self._kind()
        attrs = self._attrs()
        if kind in ("time", "frequency"):
            axis, keys = AXES[kind], self._per_vehicle()
            dim = "time" if kind == "time" else "omega"
            coords = {
                dim: (dim, self[axis], {"units": UNITS[axis], "long_name": LONG_NAMES[axis]}),
                "vehicle": ("vehicle", _np.asarray(self["vehicles"]),
                            {"long_name": "vehicle index (leader 0, followers 1..N)"}),
            }
            data = {k: ((dim, "vehicle"), self[k],
                        {"units": UNITS.get(k, ""), "long_name": LONG_NAMES.get(k, k)})
                    for k in keys}
            return xr.Dataset(data, coords=coords, attrs=attrs)
        if kind == "modes":
            coords = {"mode": ("mode", _np.arange(len(self["m"]))),
                      "m": ("mode", self["m"], {"long_name": LONG_NAMES["m"]}),
                      "phi": ("mode", self["phi"], {"units": "rad",
                                                    "long_name": LONG_NAMES["phi"]}),
                      "root": ("root", _np.arange(self["velocity"].shape[1]))}
            data = {k: (("mode", "root"), self[k], {"units": UNITS[k],
                                                    "long_name": LONG_NAMES[k]})
                    for k in ("velocity", "damping")}
            return xr.Dataset(data, coords=coords, attrs=attrs)
        frame = self.to_pandas()
        if kind == "n_list":
            frame = frame.set_index("n")
        else:
            frame.index.name = "point"
        dataset = xr.Dataset.from_dataframe(frame)
        dataset.attrs.update(attrs)
        return dataset


class ResultList(list):
    """The results of a command with n_list that returns one result per N (transient): a list
    of Results, with ``to_pandas()`` one row per N and ``to_xarray()`` over n. Its attributes
    are the results' values as arrays, one entry per N, as a sweep's columns:
    ``r.n``, ``r.predicted.half_period``."""

    def __init__(self, command, items):
        super().__init__(Result(command, item) for item in items)
        self._command = command

    def __getattr__(self, name):
        columns = _columns(self)
        if name in columns:
            return columns[name]
        raise AttributeError(f"ResultList has no values {name!r}; they are "
                             f"{', '.join(columns)}")

    def __repr__(self):
        ns = [r.get("n") for r in self]
        return f"<platoon.ResultList command={self._command!r}; {len(self)} results, n={ns}>"

    def to_pandas(self):
        pd = _pandas()
        return _n_first(pd.DataFrame([dict(_scalar_items(r)) for r in self]))

    def to_xarray(self):
        frame = self.to_pandas()
        if "n" in frame:
            frame = frame.set_index("n")
        return _xarray().Dataset.from_dataframe(frame)


def wrap(command, value):
    """The Result (dict) or ResultList (list of dicts) of `command`'s raw return value."""
    if isinstance(value, dict):
        return Result(command, value)
    if isinstance(value, list) and all(isinstance(item, dict) for item in value):
        return ResultList(command, value)
    return value
