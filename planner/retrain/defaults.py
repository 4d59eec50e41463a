"""What a calibration may fit and the retraining job's defaults.

Plain constants, apart from the modules that use them, so that the command
line can show them without loading the simulator.
"""

#: Parameters a calibration can fit: name -> (transform, lower, upper) of the
#: search box; "log" boxes are factors on the starting value, "linear" boxes
#: absolute values.  ``wear_scale`` multiplies all of Jendel's k.
FITTABLE = {
    "wear_scale": ("log", 0.1, 10.0),
    "fatigue_alpha_ei": ("log", 0.1, 10.0),
    "fatigue_beta_ei": ("linear", 0.25, 3.0),
    "wlrm_peak_damage": ("log", 0.1, 10.0),
    "wlrm_threshold_N": ("linear", 0.0, 55.0),
}
#: What ``magicwear retrain`` fits unless told otherwise: the exactly scaling ones.
DEFAULT_FIT = ("wear_scale", "fatigue_alpha_ei", "wlrm_peak_damage")
#: Perturbed scenarios per measured query of a refit unless told otherwise.
DEFAULT_SCENARIOS = 8
