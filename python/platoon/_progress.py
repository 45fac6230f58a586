"""Progress of the long commands (sweep, simulate): the ``progress`` keyword.

``progress`` is a callable ``progress(done, total, message)``, called on the calling thread with
the GIL held (at most every 50 ms, and once at the end); an exception it raises stops the run and
propagates. ``None`` (the default) shows a tqdm bar on stderr for ``sweep`` when tqdm can be
imported, and nothing otherwise; ``True`` asks for the bar for any of them; ``False`` shows
nothing.
"""

#: The commands that report progress, and whether they show a bar when progress is not given.
COMMANDS = {"sweep": True, "simulate": False}


class _Bar:
    """A tqdm bar fed with (done, total, message); closed by the command when it returns."""

    def __init__(self, tqdm, name):
        self._tqdm = tqdm
        self._name = name
        self._bar = None

    def __call__(self, done, total, message):
        if self._bar is None:
            self._bar = self._tqdm(total=total, desc=self._name, leave=False)
        self._bar.n = done
        self._bar.set_postfix_str(message, refresh=False)
        self._bar.refresh()

    def close(self):
        if self._bar is not None:
            self._bar.close()


def _tqdm():
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm


def resolve(name, progress):
    """The callable to hand to the module (or None) and the bar to close afterwards (or None)."""
    if progress is None:
        progress = COMMANDS[name]
    if progress is True:
        tqdm = _tqdm()
        if tqdm is None:
            return None, None
        bar = _Bar(tqdm, name)
        return bar, bar
    if progress is False:
        return None, None
    if not callable(progress):
        raise TypeError(f"progress = {progress!r} is invalid: must be a callable "
                        "progress(done, total, message), True, False or None")
    return progress, None
