"""The package's exception."""


class DynatrackError(Exception):
    """An error of dynatrack, with the command line's one-line message (naming the file and the
    line, frame or field, or the option)."""
