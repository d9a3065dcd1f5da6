"""rodperc stores in Python: pandas DataFrames (`open_store`) and the h5py reader (`rodperc.h5`).

    import rodperc
    s = rodperc.open_store("out/demo/campaign.h5")
    s.tasks(); s.rods(); s.trajectories(0); s.index("groups")

Use from anywhere with PYTHONPATH=/path/to/rodperc/analysis, or install it once with
`pip install -e /path/to/rodperc/analysis` (README.md, "Analysis in Python"). pandas is
imported only by open_store: `rodperc.h5` needs numpy and h5py alone (the figures use it).
"""
from . import h5  # noqa: F401

# The one version of rodperc: CMakeLists.txt's project() and analysis/pyproject.toml say the same
# (tests/py/test_architecture.py checks it).
__version__ = "0.4.0"

__all__ = ["open_store", "Store", "h5", "__version__"]


def open_store(path):
    """Opens a rodperc store read-only: a rodperc.store.Store whose tasks(), rods(),
    trajectories(tasks), index(name) and bed(task) are pandas DataFrames."""
    from .store import Store
    return Store(path)


def __getattr__(name):
    if name == "Store":
        from .store import Store
        return Store
    raise AttributeError("module 'rodperc' has no attribute %r" % name)
