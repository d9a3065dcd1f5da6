"""A rodperc store (docs/store_layout.md) as pandas DataFrames.

    import rodperc
    s = rodperc.open_store("out/demo/campaign.h5")
    tasks, rods = s.tasks(), s.rods()
    traj = s.trajectories(tasks.query("R == 7 and Lstar == 0.43").task_row)

Column names are the store's dataset names, so units are in the names as there (`_d_L`
lengths in bed-sphere diameters, `_T` times in T = sqrt(d_L/g), `_V` velocities in
V = sqrt(g d_L), `_deg` angles; no suffix: dimensionless or a count). Strings are Python str.
Every table has `task_row` (the row of /tasks) and `task_id` where it is per task or per rod.

The task state comes from the completion record as written (`done` when the record is set and
/tasks/status is 1); the checksum itself is verified by rodperc (`rodperc status STORE`).
"""
import h5py
import numpy as np
import pandas as pd

from .h5 import _text

_STATES = {0: "pending", 1: "done", 2: "failed", 3: "failed"}

# /tasks/contact, the normal contact law of a task (RunParams::contact): its stored value -> the
# sweep key's word (`run.contact`).
CONTACT_MODELS = {0: "hooke", 1: "hertz"}


def _strings(a):
    if a.dtype.kind == "S":
        return np.array([_text(v) for v in a.tolist()], dtype=object)
    return a


def _columns(group, rows, prefix=""):
    """The datasets of `group` with `rows` rows as {name: 1-D array}; (rows, w) datasets become
    name_0 .. name_{w-1}."""
    out = {}
    for name in group:
        d = group[name]
        if not isinstance(d, h5py.Dataset) or d.ndim == 0 or d.shape[0] != rows:
            continue
        a = _strings(d[()])
        if a.ndim == 1:
            out[prefix + name] = a
        elif a.ndim == 2:
            for k in range(a.shape[1]):
                out["%s%s_%d" % (prefix, name, k)] = a[:, k]
    return out


class Store:
    """A store opened read-only (h5py). Use as a context manager or call close()."""

    def __init__(self, path):
        self.path = str(path)
        self.f = h5py.File(self.path, "r")
        fmt = _text(self.f.attrs.get("format", b""))
        if fmt != "rodperc-store":
            self.f.close()
            raise ValueError("%s is not a rodperc store (format %r)" % (path, fmt))
        self.format_version = int(self.f.attrs["format_version"])
        self.attrs = {k: _text(v) for k, v in self.f.attrs.items()}
        self.n_tasks = int(self.f.attrs["n_tasks"])
        self.n_rods_total = int(self.f.attrs["n_rods_total"])
        self._tasks = None

    def close(self):
        self.f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return "rodperc.Store(%r: %d tasks, %d rods)" % (self.path, self.n_tasks, self.n_rods_total)

    # ---- tables ----
    def tasks(self):
        """One row per task (N rows): task_row, task_id, the inputs, geometry and layout of
        /tasks (contact: 0 hooke, 1 hertz, see CONTACT_MODELS; 0 for a store written before the
        column existed), the per-task results (status, rods_done, trapped, arrested, caged, unpaused,
        trap_depth_mean_d_L, ...), state ('pending', 'done', 'failed'), the fractions
        trapped_fraction, arrested_fraction, caged_fraction (of rods_done; NaN if none) and
        the /perc scalars as perc_<name>."""
        if self._tasks is None:
            n = self.n_tasks
            cols = {"task_row": np.arange(n, dtype=np.int64)}
            t = _columns(self.f["tasks"], n)
            cols["task_id"] = t.pop("id")
            comp = self.f["tasks/completion"][()].reshape(n, 4)
            for k in ("completion_0", "completion_1", "completion_2", "completion_3"):
                t.pop(k, None)
            cols.update(t)
            if "contact" not in cols:  # a store written before the column: every task was Hooke
                cols["contact"] = np.zeros(n, dtype=np.uint8)
            status = np.asarray(cols["status"], dtype=np.int64)
            cols["state"] = np.array([_STATES[int(s)] if c != 0 else "pending" for s, c in zip(status, comp[:, 0])],
                                     dtype=object)
            done = np.asarray(cols["rods_done"], dtype=float)
            with np.errstate(invalid="ignore", divide="ignore"):
                for k in ("trapped", "arrested", "caged"):
                    cols[k + "_fraction"] = np.where(done > 0, np.asarray(cols[k], float) / done, np.nan)
            for name, a in _columns(self.f["perc"], n).items():
                cols["perc_" + name] = a
            self._tasks = pd.DataFrame(cols)
        return self._tasks.copy()

    def _rows(self, tasks):
        """Task rows from None (all), a row, an id, or a list / Series / DataFrame of them."""
        if tasks is None:
            return list(range(self.n_tasks))
        if isinstance(tasks, pd.DataFrame):
            tasks = tasks["task_row"]
        elif isinstance(tasks, pd.Series) and "task_row" in tasks.index:
            tasks = [tasks["task_row"]]  # one row of tasks() (e.g. T.iloc[3]), not a column
        if isinstance(tasks, (str, bytes, int, np.integer)):
            tasks = [tasks]
        ids = None
        rows = []
        for t in tasks:
            if isinstance(t, (str, bytes)):
                if ids is None:
                    ids = {v: i for i, v in enumerate(self.tasks()["task_id"])}
                t = _text(t)
                if t not in ids:
                    raise KeyError("no task with id %r in %s" % (t, self.path))
                rows.append(ids[t])
            else:
                r = int(t)
                if not 0 <= r < self.n_tasks:
                    raise IndexError("task row %d is outside 0..%d of %s" % (r, self.n_tasks - 1, self.path))
                rows.append(r)
        return rows

    # Columns the store fills with a sentinel (-1 or 0) where they are undefined (docs/store_layout.md):
    # column -> the flag that makes them defined. rods() gives NaN (floats) or <NA> (integers) there.
    UNDEFINED_UNLESS = {
        "trap_time_T": "trapped", "trap_depth_d_L": "trapped", "theta_trap_deg": "trapped",
        "psi_trap_deg": "trapped", "Z_trap": "trapped", "distinct_trap": "trapped",
        "arrest_time_T": "arrested", "arrest_depth_d_L": "arrested",
        "entry_time_T": "entered", "inst_trap_time_T": "inst_trapped", "inst_trap_depth_d_L": "inst_trapped",
    }

    def rods(self, task=None, raw=False):
        """One row per rod (n_rods_total rows for task=None; rows of failed tasks past rods_done
        and of pending tasks are padding: has_result False): task_row, task_id, rod, has_result
        and every /rods dataset (trapped, trap_time_T, trap_depth_d_L, arrested, arrest_time_T,
        arrest_depth_d_L, caged, ..., contact_polar_trap_deg_0..15). `task`: a row, an id, or a
        list of them.

        Undefined is missing, never a sentinel value: a rod that did not trap has NaN trap time,
        depth and angles and <NA> trap contacts (so R.trap_depth_d_L.mean() is over the trapped
        rods), one that did not arrest NaN arrest time and depth, one that never entered NaN
        entry time, one the instantaneous criterion never fired for NaN inst_trap_*; padding rows
        are missing throughout. raw=True gives the stored values (the -1 and 0 sentinels)."""
        T = self.tasks()
        rows = self._rows(task)
        off = T["rod_offset"].to_numpy()
        n = T["n_rods"].to_numpy()
        sel = np.concatenate([np.arange(off[r], off[r] + n[r]) for r in rows]) if rows else np.zeros(0, np.int64)
        g = self.f["rods"]
        cols = {}
        for name, a in _columns(g, self.n_rods_total).items():
            cols[name] = a[sel]
        task_row = cols.pop("task_row").astype(np.int64)
        rod = cols.pop("rod").astype(np.int64)
        has = (T["state"].to_numpy()[task_row] != "pending") & (rod < T["rods_done"].to_numpy()[task_row])
        head = {"task_row": task_row, "task_id": T["task_id"].to_numpy()[task_row], "rod": rod, "has_result": has}
        if not raw:
            defined = {"trapped": cols["trapped"] == 1, "arrested": cols["arrested"] == 1,
                       "entered": cols["entry_time_T"] >= 0, "inst_trapped": cols["inst_trap_time_T"] >= 0}
            for name, a in list(cols.items()):
                base = "contact_polar_trap_deg" if name.startswith("contact_polar_trap_deg") else name
                flag = "trapped" if base == "contact_polar_trap_deg" else self.UNDEFINED_UNLESS.get(base)
                ok = has & defined[flag] if flag else has
                if ok.all():
                    continue
                if a.dtype.kind == "f":
                    cols[name] = np.where(ok, a, np.nan)
                elif a.dtype.kind in "iub":
                    cols[name] = pd.Series(a.astype(np.int64), dtype="Int64").where(ok, pd.NA).array
        head.update(cols)
        return pd.DataFrame(head)

    TRAJ_COLUMNS = ("z_d_L", "theta_deg", "vz_V")
    TRACE_COLUMNS = ("x_d_L", "y_d_L", "ux", "uy", "uz")

    def trajectories(self, tasks, rods=None, t_T=None, columns=None):
        """Long form, one row per (task, rod, sample) over the first n_samples samples of each
        task: task_row, task_id, rod, sample, t_T, z_d_L, theta_deg, vz_V, traced; and x_d_L,
        y_d_L, ux, uy, uz (the full state, /trace) when any selected rod is traced (NaN for the
        others). `tasks`: a row, an id, or a list / Series / DataFrame of them; `rods`: rod
        indices within each task (default all); `t_T`: (t_min, t_max), the samples in that time
        window only; `columns`: the data columns wanted (default all), e.g. ["z_d_L"]. Only the
        selected slices are read from the file. For a whole campaign's trajectories (gigabytes)
        iterate with iter_trajectories instead."""
        parts = list(self.iter_trajectories(tasks, rods, t_T, columns))
        if not parts:
            keep = [c for c in self.TRAJ_COLUMNS if columns is None or c in columns]
            return pd.DataFrame({c: [] for c in ["task_row", "task_id", "rod", "sample", "t_T"] + keep + ["traced"]})
        df = pd.concat(parts, ignore_index=True)
        for name in self.TRACE_COLUMNS:  # parts of untraced tasks have none: NaN, kept float32
            if name in df:
                df[name] = df[name].astype(np.float32)
        return df

    def iter_trajectories(self, tasks, rods=None, t_T=None, columns=None, chunk_rods=256):
        """trajectories(), a DataFrame per chunk of at most chunk_rods rods of one task, read
        lazily: memory stays at one chunk whatever the store holds."""
        T = self.tasks()
        rows = self._rows(tasks)
        want = None if rods is None else np.atleast_1d(np.asarray(rods, dtype=np.int64))
        unknown = set(columns or []) - set(self.TRAJ_COLUMNS) - set(self.TRACE_COLUMNS)
        if unknown:
            raise KeyError("no trajectory columns %s (there are %s)"
                           % (sorted(unknown), ", ".join(self.TRAJ_COLUMNS + self.TRACE_COLUMNS)))
        traj_cols = [c for c in self.TRAJ_COLUMNS if columns is None or c in columns]
        trace_cols = [c for c in self.TRACE_COLUMNS if columns is None or c in columns]
        g, tr = self.f["traj"], self.f["trace"] if "trace" in self.f else None
        for r in rows:
            o, n, ns = int(T.rod_offset[r]), int(T.n_rods[r]), int(T.n_samples[r])
            dt = float(T.sample_interval_T[r])
            j0, j1 = 0, ns
            if t_T is not None:
                j0 = max(0, int(np.ceil(t_T[0] / dt - 1e-9)))
                j1 = min(ns, int(np.floor(t_T[1] / dt + 1e-9)) + 1)
            k_all = np.arange(n) if want is None else want
            if len(k_all) and (k_all.min() < 0 or k_all.max() >= n):
                raise IndexError("rods %s are outside 0..%d of task row %d" % (list(k_all), n - 1, r))
            if j1 <= j0 or not len(k_all):
                continue
            ntr = int(T.n_trace[r]) if "n_trace" in T else 0
            to = int(T.trace_offset[r]) if ntr > 0 else 0
            m = j1 - j0
            for c0 in range(0, len(k_all), chunk_rods):
                k = k_all[c0:c0 + chunk_rods]
                lo, hi = int(k.min()), int(k.max()) + 1  # one contiguous read per chunk
                part = {
                    "task_row": np.repeat(np.int64(r), len(k) * m),
                    "task_id": np.repeat(np.array([T.task_id[r]], dtype=object), len(k) * m),
                    "rod": np.repeat(k, m),
                    "sample": np.tile(np.arange(j0, j1, dtype=np.int64), len(k)),
                    "t_T": np.tile(np.arange(j0, j1) * dt, len(k)),
                }
                for name in traj_cols:
                    part[name] = g[name][o + lo:o + hi, j0:j1][k - lo].reshape(-1)
                traced = k < ntr
                part["traced"] = np.repeat(traced, m)
                if tr is not None and ntr > 0:
                    for name in trace_cols:
                        a = np.full((len(k), m), np.nan, np.float32)
                        kt = k[traced]
                        if len(kt):
                            a[traced] = tr[name][to + int(kt.min()):to + int(kt.max()) + 1, j0:j1][kt - int(kt.min())]
                        part[name] = a.reshape(-1)
                yield pd.DataFrame(part)

    def has_index(self):
        return "index" in self.f and "complete" in self.f["index"].attrs

    def index_tables(self):
        """Names of the /index tables (empty before `rodperc index STORE`)."""
        if not self.has_index():
            return []
        return [n for n in _text(self.f["index"].attrs["tables"]).split(";") if n]

    def index(self, name="groups"):
        """An /index table (docs/index.md) as a DataFrame: tasks, groups_n, groups, critical,
        excluded, unfitted. (rows, w) columns become name_0 .. name_{w-1}."""
        if not self.has_index():
            raise KeyError("%s has no complete /index: run `rodperc index %s`" % (self.path, self.path))
        if name not in self.index_tables():
            raise KeyError("no /index table %r in %s (tables: %s)" % (name, self.path, ", ".join(self.index_tables())))
        g = self.f["index"][name]
        cols = [c for c in _text(g.attrs["columns"]).split(";") if c]
        out = {}
        for c in cols:
            a = _strings(g[c][()])
            if a.ndim == 2:
                for k in range(a.shape[1]):
                    out["%s_%d" % (c, k)] = a[:, k]
            else:
                out[c] = a
        return pd.DataFrame(out)

    def units(self, group, name):
        """The `units` attribute of a dataset, e.g. units('rods', 'trap_time_T') == 'T'."""
        return _text(self.f[group][name].attrs.get("units", b""))

    def bed(self, task):
        """The bed of a task (row or id): a DataFrame x_d_L, y_d_L, z_d_L, diameter_d_L (one row
        per sphere) with the periodic box (Lx, Ly, Lz) in .attrs['box_d_L']."""
        rows = self._rows(task)
        if len(rows) != 1:
            raise ValueError("bed() takes one task (a row, an id or one row of tasks()), got %d" % len(rows))
        r = rows[0]
        b = self.f["beds"][self.tasks().bed_id[r]]
        p = b["positions_d_L"][()]
        df = pd.DataFrame({"x_d_L": p[:, 0], "y_d_L": p[:, 1], "z_d_L": p[:, 2], "diameter_d_L": b["diameters_d_L"][()]})
        df.attrs["box_d_L"] = tuple(float(x) for x in b["box_d_L"][()])
        return df

