"""Reading and writing other programs' bow files: :mod:`bowlib.io.virtualbow` (VirtualBow 0.9.x
``.bow`` files)."""

from . import virtualbow

__all__ = ["virtualbow", "load_any", "dump_any"]


def load_any(path):
    """A :class:`bowlib.Bow` from a bowlib TOML file (``.toml``) or a VirtualBow file
    (``.bow``), by the file's extension."""
    from pathlib import Path
    from ..bow import BowFileError, load
    suffix = Path(path).suffix.lower()
    if suffix == ".bow":
        return virtualbow.load(path)
    if suffix == ".toml":
        return load(path)
    raise BowFileError(f"{Path(path).name}: unknown kind of bow file {suffix!r}; use .toml "
                       f"(bowlib) or .bow (VirtualBow)")


def dump_any(bow, path):
    """Write ``bow`` as a bowlib TOML file (``.toml``) or a VirtualBow file (``.bow``)."""
    from pathlib import Path
    from ..bow import BowFileError, dump
    suffix = Path(path).suffix.lower()
    if suffix == ".bow":
        return virtualbow.dump(bow, path)
    if suffix == ".toml":
        return dump(bow, path)
    raise BowFileError(f"{Path(path).name}: unknown kind of bow file {suffix!r}; use .toml "
                       f"(bowlib) or .bow (VirtualBow)")
