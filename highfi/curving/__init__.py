"""Quasi-static curving of a two-axle bogie: the model and its solver.

:mod:`highfi.curving.model` holds the physics (frames, unknowns, equations,
the compiled contact kernels and residual, the named parameters);
:mod:`highfi.curving.solver` the equilibrium solver around it;
:mod:`highfi.curving.offsets` the bogie's states at a lateral offset from
its equilibrium (the contact scatter).
"""

from highfi.curving.model import (GAUGE_BAND_RAD, POINT_FIELDS, STATE_FIELDS, ContactWork,
                                  CurvingParameters, GeometryTable, contact_work, creepages,
                                  curving_parameters, gauge_weight, geometry_table, residual,
                                  wheel_contact_forces, wheelset_state)
from highfi.curving.solver import CONVERGED_RESIDUAL, equilibrium, initial_state, solve_curving

__all__ = ["solve_curving", "equilibrium", "initial_state", "CONVERGED_RESIDUAL",
           "CurvingParameters", "curving_parameters", "GeometryTable", "geometry_table",
           "ContactWork", "contact_work", "STATE_FIELDS", "wheelset_state", "POINT_FIELDS",
           "GAUGE_BAND_RAD", "gauge_weight", "creepages", "wheel_contact_forces", "residual"]
