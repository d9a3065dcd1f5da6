"""The Python package analysis/rodperc on a small real campaign store (rodperc sweep at -n 2
with traced rods, then rodperc index): every DataFrame has the store's row counts, the
documented dtypes and the store's units in its column names, the values are the datasets';
the package imports from any directory through PYTHONPATH; figures.py's reader still works;
docs/example_notebook.py runs on the store."""
import json
import os
import shutil
import subprocess
import sys
import unittest

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402

SRC = os.path.abspath(cu.SRC)
ANALYSIS = os.path.join(SRC, "analysis")
sys.path.insert(0, ANALYSIS)
import rodperc  # noqa: E402

SUFFIX_UNITS = {"_d_L": "d_L", "_T": "T", "_V": "V", "_deg": "deg"}


class PackageTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.spec = spec = os.path.join(cls.dir, "small.json")
        with open(spec, "w") as f:
            json.dump({"name": "pkg", "bed": {"n_bed": 200},
                       "run": {"n_rods": 10, "t_end_T": 12, "trace_rods": 3},
                       "grid": {"R": [7], "Lstar": [0.43, 1.0], "n": "auto", "seeds": [1]},
                       "tasks": [{"R": 5, "A": 5, "n": 5, "seed": 1}]}, f)
        cls.path = os.path.join(cls.dir, "small.h5")
        r = cu.sweep(2, spec, cls.path)
        assert r.returncode == 0, r.stderr
        r = cu.run([cu.BIN, "index", cls.path])
        assert r.returncode == 0, r.stderr
        cls.s = rodperc.open_store(cls.path)
        cls.f = h5py.File(cls.path, "r")

    @classmethod
    def tearDownClass(cls):
        cls.s.close()
        cls.f.close()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_tasks(self):
        T = self.s.tasks()
        N = int(self.f.attrs["n_tasks"])
        self.assertEqual(N, 3)
        self.assertEqual(len(T), N)
        self.assertEqual(list(T.task_row), list(range(N)))
        ids = [x.decode().rstrip("\0") for x in self.f["tasks/id"][()]]
        self.assertEqual(list(T.task_id), ids)
        self.assertEqual(set(T.state), {"done"})
        for col, dt in (("R", np.float64), ("n_rods", np.int32), ("trapped", np.int32), ("arrested", np.int32),
                        ("caged", np.int32), ("seed", np.uint64), ("trace_rods", np.int32), ("n_trace", np.int32),
                        ("trap_depth_mean_d_L", np.float64), ("t_end_T", np.float64), ("perc_samples", np.int64)):
            self.assertEqual(T[col].dtype, dt, col)
            src = self.f["perc/samples"] if col == "perc_samples" else self.f["tasks"][col]
            np.testing.assert_array_equal(T[col].to_numpy(), src[()], err_msg=col)
        self.assertEqual(list(T.trace_rods), [3, 3, 3])
        np.testing.assert_allclose(T.trapped_fraction, T.trapped / T.rods_done)
        self.assertGreater(T.trapped.sum(), 0, "the small sweep should trap rods (L* = 1)")
        # Units in the names, as in the store.
        checked = 0
        for col in T.columns:
            if col in self.f["tasks"]:
                units = self.f["tasks"][col].attrs["units"]
                units = units.decode() if isinstance(units, bytes) else units
                for suf, u in SUFFIX_UNITS.items():
                    if col.endswith(suf):
                        self.assertEqual(units, u, col)
                        checked += 1
        self.assertGreater(checked, 15)
        self.assertEqual(self.s.units("rods", "trap_time_T"), "T")

    def test_rods(self):
        R = self.s.rods()
        self.assertEqual(len(R), int(self.f.attrs["n_rods_total"]))
        self.assertEqual(len(R), 30)
        np.testing.assert_array_equal(R.task_row, self.f["rods/task_row"][()])
        np.testing.assert_array_equal(R.rod, self.f["rods/rod"][()])
        raw = self.s.rods(raw=True)
        for col in ("trapped", "trap_depth_d_L", "trap_time_T", "arrested", "arrest_time_T", "arrest_depth_d_L", "caged",
                    "Z_trap", "final_z_d_L"):
            self.assertIn(col, raw)
            self.assertEqual(raw[col].dtype, self.f["rods"][col].dtype, col)
            np.testing.assert_array_equal(raw[col].to_numpy(), self.f["rods"][col][()], err_msg=col)
        # Undefined is missing, not a sentinel: the stored value where defined, NaN / <NA> elsewhere.
        trapped, arrested = raw.trapped.to_numpy() == 1, raw.arrested.to_numpy() == 1
        self.assertTrue(0 < trapped.sum() < len(R), "the store should hold trapped and free rods")
        for col, ok in (("trap_depth_d_L", trapped), ("trap_time_T", trapped), ("theta_trap_deg", trapped),
                        ("Z_trap", trapped), ("distinct_trap", trapped), ("arrest_time_T", arrested),
                        ("arrest_depth_d_L", arrested), ("contact_polar_trap_deg_0", trapped)):
            v = R[col]
            self.assertTrue(v[~ok].isna().all(), col)
            if col != "contact_polar_trap_deg_0":
                self.assertFalse(v[ok].isna().any(), col)
                np.testing.assert_array_equal(v[ok].to_numpy(dtype=float), raw[col][ok].to_numpy(dtype=float), col)
        self.assertAlmostEqual(R.trap_depth_d_L.mean(), raw.trap_depth_d_L[trapped].mean())
        for col in ("trapped", "arrested", "final_z_d_L"):
            np.testing.assert_array_equal(R[col].to_numpy(), raw[col].to_numpy(), err_msg=col)
        self.assertTrue(R.has_result.all())
        self.assertIn("contact_polar_trap_deg_15", R)
        T = self.s.tasks()
        for row in range(3):
            one = self.s.rods(row)
            self.assertEqual(len(one), T.n_rods[row])
            self.assertEqual(int(one.trapped.sum()), T.trapped[row])
            self.assertEqual(int(one.arrested.sum()), T.arrested[row])
            self.assertEqual(set(one.task_id), {T.task_id[row]})
        self.assertEqual(len(self.s.rods(T.task_id[1])), T.n_rods[1])
        self.assertEqual(len(self.s.rods([0, 2])), T.n_rods[0] + T.n_rods[2])
        with self.assertRaises(KeyError):
            self.s.rods("nosuchtask")

    def test_trajectories(self):
        T = self.s.tasks()
        tr = self.s.trajectories(T)
        self.assertEqual(len(tr), int((T.n_rods * T.n_samples).sum()))
        for col, dt in (("z_d_L", np.float32), ("theta_deg", np.float32), ("vz_V", np.float32), ("x_d_L", np.float32),
                        ("ux", np.float32), ("t_T", np.float64), ("rod", np.int64), ("traced", bool)):
            self.assertEqual(tr[col].dtype, dt, col)
        self.assertEqual(int(tr.traced.sum()), int((T.n_trace * T.n_samples).sum()))
        row = 1
        o, ns, to = int(T.rod_offset[row]), int(T.n_samples[row]), int(T.trace_offset[row])
        one = self.s.trajectories(row, rods=[0, 4])
        self.assertEqual(len(one), 2 * ns)
        np.testing.assert_array_equal(one.z_d_L.to_numpy()[:ns], self.f["traj/z_d_L"][o, :ns])
        np.testing.assert_array_equal(one.z_d_L.to_numpy()[ns:], self.f["traj/z_d_L"][o + 4, :ns])
        np.testing.assert_array_equal(one.x_d_L.to_numpy()[:ns], self.f["trace/x_d_L"][to, :ns])
        self.assertTrue(np.isnan(one.x_d_L.to_numpy()[ns:]).all())  # rod 4 is not traced
        np.testing.assert_allclose(one.t_T.to_numpy()[:ns], np.arange(ns) * T.sample_interval_T[row])
        # The traced state agrees with theta where both exist.
        t = tr[tr.traced]
        np.testing.assert_allclose(np.cos(np.radians(t.theta_deg.astype(float))), np.abs(t.uz), atol=2e-6)

    def test_trajectories_filtered_and_lazy(self):
        T = self.s.tasks()
        full = self.s.trajectories(T)
        row, dt = 1, float(T.sample_interval_T[1])
        # A time window and one column: only those samples and that column.
        w = self.s.trajectories(row, rods=[2, 3], t_T=(1.0, 2.0), columns=["z_d_L"])
        self.assertNotIn("theta_deg", w)
        self.assertNotIn("x_d_L", w)
        self.assertTrue(((w.t_T >= 1.0 - 1e-9) & (w.t_T <= 2.0 + 1e-9)).all())
        ref = full[(full.task_row == row) & full.rod.isin([2, 3]) & (full.t_T >= 1 - 1e-9) & (full.t_T <= 2 + 1e-9)]
        self.assertEqual(len(w), len(ref))
        self.assertGreater(len(w), 2 * (1.0 / dt - 2))
        np.testing.assert_array_equal(w.z_d_L.to_numpy(), ref.z_d_L.to_numpy())
        # Chunks of 3 rods add up to the whole, in order.
        chunks = list(self.s.iter_trajectories(T, chunk_rods=3))
        self.assertGreater(len(chunks), len(T))
        self.assertTrue(all(c.rod.nunique() <= 3 for c in chunks))
        import pandas as pd
        again = pd.concat(chunks, ignore_index=True)
        np.testing.assert_array_equal(again.z_d_L.to_numpy(), full.z_d_L.to_numpy())
        np.testing.assert_array_equal(again.rod.to_numpy(), full.rod.to_numpy())
        with self.assertRaises(KeyError):
            self.s.trajectories(row, columns=["nosuch"])

    def test_bed_of_a_table_row(self):
        T = self.s.tasks()
        a, b = self.s.bed(T.iloc[1]), self.s.bed(int(T.task_row[1]))
        np.testing.assert_array_equal(a.x_d_L.to_numpy(), b.x_d_L.to_numpy())
        self.assertEqual(len(self.s.rods(T.iloc[1])), T.n_rods[1])
        with self.assertRaises(ValueError):
            self.s.bed(T)

    def test_index_tables(self):
        names = self.s.index_tables()
        for name in ("tasks", "groups", "groups_n", "critical"):
            self.assertIn(name, names)
            df = self.s.index(name)
            g = self.f["index"][name]
            cols = [c for c in g.attrs["columns"].split(";") if c] if isinstance(g.attrs["columns"], str) else \
                [c for c in g.attrs["columns"].decode().split(";") if c]
            self.assertEqual(len(df), g[cols[0]].shape[0], name)
        G = self.s.index("groups")
        self.assertEqual(len(G), 3)  # (7, 0.43), (7, 1.0), (5, 1.0)
        self.assertEqual(G.R.dtype, np.float64)
        self.assertIn("lambda_d_L", G)
        self.assertIn("vp_V", G)
        with self.assertRaises(KeyError):
            self.s.index("nosuchtable")

    def test_plan_sizes_the_store_with_its_traces(self):
        r = cu.run([cu.BIN, "plan", self.spec, "--json", "--rate", "10"])
        self.assertEqual(r.returncode, 0, r.stderr)
        plan = json.loads(r.stdout)
        S, nt = int(self.f.attrs["max_samples"]), int(self.f.attrs["n_trace_total"])
        self.assertEqual(nt, 9)
        self.assertEqual(plan["traced_rods"], nt)
        self.assertEqual(plan["trace_bytes"], 20 * nt * S)  # 5 f32 per traced sample
        used = []
        self.f.visititems(lambda n, o: used.append(o.id.get_storage_size())
                          if isinstance(o, h5py.Dataset) and not n.startswith(("index", "meta")) else None)
        self.assertLess(abs(plan["store_data_bytes"] - sum(used)), 0.02 * sum(used), (plan["store_data_bytes"], sum(used)))
        self.assertGreaterEqual(plan["store_bytes"], plan["store_data_bytes"])  # plus HDF5 metadata

    def test_bed(self):
        b = self.s.bed(0)
        self.assertEqual(len(b), 200)
        self.assertEqual(len(b.attrs["box_d_L"]), 3)

    def test_refuses_a_file_that_is_not_a_store(self):
        bed = os.path.join(self.dir, "bed.h5")
        r = cu.run([cu.BIN, "bed", "--seed", "2", "--n-bed", "30", "--out", bed, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        with self.assertRaises(ValueError) as e:
            rodperc.open_store(bed)
        self.assertIn("not a rodperc store", str(e.exception))

    def test_import_from_any_directory(self):
        code = ("import rodperc; s = rodperc.open_store(%r); print(len(s.tasks()), len(s.rods()))" % self.path)
        env = dict(os.environ, PYTHONPATH=os.path.abspath(ANALYSIS))
        r = subprocess.run([sys.executable, "-c", code], cwd=self.dir, env=env, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.split(), ["3", "30"])
        # The h5py reader of figures.py, through the package and the old module name.
        code = ("import rodperc_h5, rodperc.h5 as h; s = rodperc_h5.Store(%r); assert s.n_tasks == 3; "
                "assert h.Store is rodperc_h5.Store; print(s.index.rows('groups'))" % self.path)
        r = subprocess.run([sys.executable, "-c", code], cwd=self.dir, env=env, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stdout.strip(), "3")

    def test_example_notebook(self):
        out = os.path.join(self.dir, "nb")
        os.makedirs(out)
        r = subprocess.run([sys.executable, os.path.join(SRC, "docs", "example_notebook.py"), self.path,
                            "--R", "7", "--Lstar", "1.0", "--out", out], cwd=self.dir, capture_output=True, text=True,
                           env=dict(os.environ, MPLBACKEND="Agg"))
        self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
        self.assertIn("R = 7, L* = 1: 1 tasks, 10 rods", r.stdout)
        self.assertIn("index row (R = 7, L* = 1)", r.stdout)
        self.assertIn("lambda_d_L", r.stdout)
        for png in ("example_zbar.png", "example_trapped_fraction.png"):
            self.assertGreater(os.path.getsize(os.path.join(out, png)), 1000, png)


if __name__ == "__main__":
    unittest.main(verbosity=2)
