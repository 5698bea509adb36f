"""Errors raised by model code; each message names its culprit.

The FMU adapters turn a `ModelError` into an FMI status and a log message
(see `components.fmu.ports`), so model code never needs to know about FMI.
"""


class ModelError(ValueError):
    """Base class of every error the model code raises on purpose."""


class ConfigurationError(ModelError):
    """A parameter is out of its domain (named in the message)."""


class InputError(ModelError):
    """An input signal is unusable, e.g. not finite (named in the message)."""


class InconsistentStateError(ModelError):
    """A state violates a constraint beyond tolerance (e.g. the grasp closure)."""


class SingularConfiguration(ModelError):
    """A Jacobian or grasp matrix lost rank; the message gives time and condition number."""


class IntegrationError(ModelError):
    """The ODE integrator failed to reach the end of the communication step."""


def require_finite(signals, names):
    """Raise InputError naming the first of `names` whose value in `signals` is not finite."""
    for name in names:
        value = signals[name]
        if value != value or value in (float("inf"), float("-inf")):
            raise InputError(f"input {name} is not finite: {value!r}")
