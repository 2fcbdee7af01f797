"""Exceptions that the CLI turns into a one-line error message and a non-zero exit."""


class AgentsError(Exception):
    """Base class: an error a user can fix (bad input), reported without a traceback."""


class UsageError(AgentsError):
    """Bad command-line input: unknown env id, bad path, bad number, unknown preset."""


class CheckpointError(AgentsError):
    """A checkpoint is missing, corrupt, or does not match the requested env/architecture."""


class EnvStateError(AgentsError):
    """A saved env snapshot cannot be restored into these envs (another model, other envs)."""
