"""Independent checks of the model, kept apart from the models they check.

* :mod:`~bowlib.check.mass_spring` — a plain Cartesian mass–spring solver of the shot (flexible
  string), sharing no dynamics code with :mod:`bowlib.models.detailed`;
* :mod:`~bowlib.check.trial` — the blind trial of the diagnosis: recordings made with concealed
  effects by code that :mod:`bowlib.diagnose` never imports (``python -m bowlib.trial``);
* :mod:`~bowlib.check.model_error` — the diagnosis's speed model error, re-derived from what the
  two simulators differ by (``python -m bowlib.check.model_error``).
"""
