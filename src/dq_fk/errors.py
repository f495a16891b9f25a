"""The one exception type the library raises for bad input."""


class InputError(ValueError):
    """Bad input: the message names the file, field, joint or argument."""
