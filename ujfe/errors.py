"""The one error type for bad input: a single line naming the field and what is allowed."""


class InputError(ValueError):
    """Bad user input (case file, CLI argument, API parameter).

    The message is one line: ``<field>: <what is allowed>, got <value>``. The CLIs turn it into
    that line on stderr and exit code 2, with no traceback and nothing written.
    """
