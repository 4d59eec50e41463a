"""highfi: the high-fidelity wheel-rail contact, wear and fatigue simulator.

The model chain: profiles -> contact
geometry -> Hertz ellipse -> FASTSIM tangential contact -> quasi-static
curving per wheel state and offset of the contact scatter -> damage models;
:func:`evolve` wears the rail profiles under a scenario's traffic.
Everything inside this package is in SI units (m, N, Pa, s, rad); profile
coordinates are in mm, as in the files they come from.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("magicwear")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = ["Scenario", "ScenarioResult", "simulate", "simulate_batch", "evolve", "Evolution",
           "DamageParameters"]
# Where each lazily imported name lives.
_MODULES = {"evolve": "highfi.evolution", "Evolution": "highfi.evolution",
            "DamageParameters": "highfi.damage"}


def __getattr__(name):
    # The simulator pulls in every compiled kernel: import it on first use only,
    # so that ``import highfi.profiles`` stays light.
    if name in __all__:
        from importlib import import_module
        return getattr(import_module(_MODULES.get(name, "highfi.simulation")), name)
    raise AttributeError(f"module 'highfi' has no attribute {name!r}")
