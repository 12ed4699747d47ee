"""The one exception type a user sees.

Every error caused by the user's input (a bag, a config, a parameter value) is raised as
:class:`UserError` carrying one sentence. The CLI and the node turn it into one line and a
non-zero exit (or a refused parameter); tracebacks only with ``--debug``.
"""


class UserError(Exception):
    """An error in the user's input, described in one sentence."""
