"""bowlib: the mechanics of the bow and arrow.

The public face: design files (:func:`load`, :func:`preset`), exact statics (:func:`draw_curve`),
shots of any dynamic model (:func:`shoot`), sweeps (:func:`sweep`), recordings and the diagnosis of
what physics a recording shows that the design lacks (:func:`load_recording`, :func:`diagnose`).
SI units inside; :mod:`bowlib.units` converts at the edges.
"""

from . import units
from .bow import Bow, BowFileError, load, loads, dump, dumps, preset, presets, load_bow
from .statics import brace, draw_curve, discretise, scale_to_draw_weight

__version__ = "0.1.0"
__all__ = ["units", "Bow", "BowFileError", "load", "loads", "dump", "dumps", "preset", "presets",
           "load_bow", "brace", "draw_curve", "discretise", "scale_to_draw_weight", "shoot",
           "sweep", "load_recording", "diagnose"]


def shoot(bow: Bow, arrow_mass: float | None = None, model: str = "detailed", **options):
    """Shoot ``bow`` (arrow ``arrow_mass`` [kg], default the file's) with ``model`` — one of
    ``"hickman"``, ``"marlow"``, ``"simple"``, ``"detailed"`` — and return its
    :class:`~bowlib.shot.Shot`; ``options`` go to that model's ``shoot``."""
    from . import models
    return models.get(model).shoot(bow, arrow_mass, **options)


def sweep(bows, arrow_masses, model: str = "detailed", **options):
    """Every design of ``bows`` with every arrow of ``arrow_masses``, in parallel
    (:func:`bowlib.sweep.sweep`)."""
    from .sweep import sweep as _sweep
    return _sweep(bows, arrow_masses, model=model, **options)


def load_recording(path):
    """A recording (force-draw curve, let-down, chronograph speeds) from a JSON or CSV file
    (:func:`bowlib.recording.load`)."""
    from .recording import load as _load
    return _load(path)


def diagnose(bow: Bow, recording, **options):
    """What physics ``recording`` shows that the design ``bow`` lacks
    (:func:`bowlib.diagnose.diagnose`)."""
    from .diagnose import diagnose as _diagnose
    return _diagnose(bow, recording, **options)
