"""Compatibility shim: the h5py reader moved to the package `rodperc` (analysis/rodperc/h5.py).

`import rodperc_h5` keeps working for scripts in analysis/ (validation_report.py); new code
uses `import rodperc` (`rodperc.open_store` for pandas DataFrames, `rodperc.h5.Store` for
numpy arrays).
"""
from rodperc.h5 import Index, Store, _text  # noqa: F401
