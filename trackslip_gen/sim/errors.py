"""The two ways a simulation request fails: bad configuration, or a diverging run."""


class ConfigError(ValueError):
    """A scenario that cannot be run as given (one line, names the key and the value)."""


class DivergenceError(RuntimeError):
    """The closed loop left the finite numbers (or its controller failed) at time ``t``, s;
    the message names it too."""

    def __init__(self, message: str, t: float) -> None:
        super().__init__(message)
        self.t = t
