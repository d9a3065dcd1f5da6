"""Read a rodperc store (docs/store_layout.md) and its /index (docs/index.md) with h5py: numpy arrays.

Only numpy and h5py; every array is returned in the store's reduced units (lengths d_L, times
T = sqrt(d_L/g), velocities V = sqrt(g d_L), angles in degrees).
"""
import os

import h5py
import numpy as np


def _text(x):
    if isinstance(x, bytes):
        return x.decode("utf-8", "replace").rstrip("\0")
    if isinstance(x, np.ndarray) and x.dtype.kind == "S":
        return np.array([_text(v) for v in x.tolist()], dtype=object)
    return x


class Store:
    """A store opened read-only. `tasks` is a dict of /tasks columns (numpy arrays)."""

    def __init__(self, path):
        self.path = path
        self.name = os.path.basename(path)
        self.f = h5py.File(path, "r")
        if _text(self.f.attrs.get("format", b"")) != "rodperc-store":
            raise ValueError("%s is not a rodperc store" % path)
        t = self.f["tasks"]
        self.tasks = {k: _text(t[k][()]) for k in t.keys() if t[k].ndim == 1}
        self.n_tasks = len(self.tasks["id"])
        comp = t["completion"][()]
        # Done as recorded (the checksum is verified by rodperc itself: rodperc status / index).
        self.done = (comp[:, 0] != 0) & (self.tasks["status"] == 1)
        self.index = Index(self.f["index"]) if "index" in self.f and "complete" in self.f["index"].attrs else None

    def close(self):
        self.f.close()

    # ---- per task ----
    def rods(self, row, name):
        o, n = int(self.tasks["rod_offset"][row]), int(self.tasks["n_rods"][row])
        return self.f["rods"][name][o:o + n]

    def traj(self, row, name="z_d_L", rods=None):
        o, n = int(self.tasks["rod_offset"][row]), int(self.tasks["n_rods"][row])
        ns = int(self.tasks["n_samples"][row])
        d = self.f["traj"][name]
        if rods is None:
            return d[o:o + n, :ns]
        rods = np.asarray(rods, dtype=int)
        return np.stack([d[o + int(i), :ns] for i in rods]) if len(rods) else np.zeros((0, ns), np.float32)

    def times(self, row):
        return np.arange(int(self.tasks["n_samples"][row])) * float(self.tasks["sample_interval_T"][row])

    def perc(self, row, name):
        return self.f["perc"][name][row]

    def contacts(self, row):
        # Rod k owns rows o + k*cs .. o + k*cs + rods/contact_count[k] (store format 5), in rod order.
        o, cap = int(self.tasks["contact_offset"][row]), int(self.tasks["contact_capacity"][row])
        ro, nr = int(self.tasks["rod_offset"][row]), int(self.tasks["n_rods"][row])
        if cap == 0 or nr == 0:
            return np.zeros((0, 3), np.float32)
        cs = cap // nr
        pts = self.f["contacts/points"][o:o + cap].reshape(nr, cs, 3)
        used = self.f["rods/contact_count"][ro:ro + nr]
        keep = np.arange(cs)[None, :] < used[:, None]
        return pts[keep]

    def bed(self, bed_id):
        return self.f["beds"][bed_id]

    def bed_ids(self):
        return [_text(x) for x in self.f["beds/ids"][()].tolist()]


class Index:
    """The /index group: tables as dicts of numpy arrays (strings as Python str)."""

    def __init__(self, g):
        self.attrs = {k: _text(v) for k, v in g.attrs.items()}
        self.tables = {}
        for name in _text(g.attrs["tables"]).split(";"):
            if not name:
                continue
            tg = g[name]
            cols = _text(tg.attrs["columns"]).split(";")
            self.tables[name] = {c: _text(tg[c][()]) for c in cols if c}

    def table(self, name):
        return self.tables.get(name, {})

    def rows(self, name):
        t = self.tables.get(name, {})
        return len(next(iter(t.values()))) if t else 0
