"""Rail conditions a scenario names, kept apart from the simulator so that
input validation (the planner's network reader, the query service) can
check them without loading the Numba kernels."""

#: Lubrication states of the rail: ``dry``; ``wet`` (natural moisture, lower
#: rail-top friction and wear); ``greased`` (gauge-face lubrication).
LUBRICATION_STATES = ("dry", "wet", "greased")

#: Normal-contact models of the damage patches: Hertz's ellipse from the
#: curvatures at the contact point, or the non-Hertzian patch from the
#: profiles' separation across it (:mod:`highfi.nonhertz`).
NORMAL_MODELS = ("hertz", "non-hertzian")
#: Tangential-contact models: Kalker's FASTSIM (three flexibilities), or
#: Kalker's exact half-space theory of steady rolling (:mod:`highfi.halfspace`),
#: which resolves spin-dominated contacts at a thousand times the cost.
TANGENTIAL_MODELS = ("fastsim", "exact")
