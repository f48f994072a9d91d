"""The package's domain exception."""


class ArrangementError(ValueError):
    """A request the arrangement model cannot answer (bad room, unknown class, no valid human).

    Subclasses ValueError so that callers checking inputs generically still catch it.
    """
