"""tanspace: formula (9) normal-mapping transform in hardware, with its models,
testbenches and evidence. The NumPy models live in :mod:`tanspace.model`."""

__version__ = "0.1.0"
