"""Shared helpers for the campaign tests: run rodperc under mpirun, compare stores."""
import hashlib
import json
import os
import subprocess
import tempfile

import h5py
import numpy as np

BIN = os.environ.get("RODPERC_BIN", "build/rodperc")
SRC = os.environ.get("RODPERC_SOURCE_DIR", ".")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           HDF5_USE_FILE_LOCKING="FALSE", OMPI_MCA_rmaps_base_oversubscribe="1")
# Results that legitimately differ between runs of the same task.
RUNTIME = {"/tasks/wall_s", "/tasks/rank", "/tasks/attempts", "/tasks/dem_lanes"}


def sweep_file(name):
    return os.path.join(SRC, "sweeps", name)


def mpirun_cmd(n, *args):
    return ["mpirun", "--oversubscribe", "-n", str(n), BIN, *args]


def run(cmd, timeout=600, **kw):
    return subprocess.run(cmd, env=ENV, capture_output=True, text=True, timeout=timeout, **kw)


def sweep(n, sweep_path, store, *extra, timeout=600):
    return run(mpirun_cmd(n, "sweep", sweep_path, "--store", store, "--quiet", *extra), timeout=timeout)


def status(store):
    r = run([BIN, "status", store, "--json"])
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def datasets(path):
    """Every dataset of a store as {name: bytes}, runtime fields left out."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and "/" + name not in RUNTIME:
                out["/" + name] = obj[()].tobytes() if obj.shape != () else np.array(obj[()]).tobytes()
        f.visititems(visit)
    return out


def file_digest(path):
    with open(path, "rb") as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def tmpdir():
    return tempfile.mkdtemp(prefix="rodperc_py_")
