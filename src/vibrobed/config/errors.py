"""The error every invalid setting raises."""


class ConfigError(ValueError):
    """An invalid configuration value (message: one line, names the field)."""
