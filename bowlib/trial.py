"""``python -m bowlib.trial``: the blind trial of the diagnosis (:mod:`bowlib.check.trial`)."""

from .check.trial import main

if __name__ == "__main__":
    raise SystemExit(main())
