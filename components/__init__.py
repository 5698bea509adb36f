"""Model code and FMU adapters for the dual-arm space robot co-simulation.

Layers (imports point only downward):
``interfaces`` and ``errors`` (the signal contract as data), the model packages
``dynamics``, ``control``, ``geometry`` (plain Python, no FMI), and ``fmu``
(the pythonfmu adapters, the only importer of pythonfmu).
"""
__version__ = "0.1.0"
