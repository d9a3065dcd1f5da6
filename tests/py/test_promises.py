"""The store's promises (docs/store_layout.md) checked on a real campaign store, each where it can
break: the contact points the package returns are exactly the used rows of each rod's slot (as
many as the rods' contact counts say, none of the NaN padding); the package's trajectories and
rods have the task's rows and samples, not the store's padding; a task's /perc sums are its
rods' partial sums added in rod order; the per-task counts are those of its rods; a task that
fails numerically is recorded with its reason while the others finish (exit 4); and the
completion checksum covers the sign byte of a task's last /perc sums and of its last rod's
arrest time (`rodperc status` calls the task corrupt, restoring the byte makes it done)."""
import json
import os
import shutil
import sys
import unittest

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402

sys.path.insert(0, os.path.join(os.path.abspath(cu.SRC), "analysis"))
import rodperc  # noqa: E402
from rodperc.h5 import Store as H5Store  # noqa: E402


class Promises(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        spec = os.path.join(cls.dir, "promises.json")
        # Rods that trap (contact points in some slots, not all full) and rods that pass; a
        # task with fewer samples than the store's rows hold (padding past n_samples), and one
        # that fails numerically (its rods past rods_done are padding).
        with open(spec, "w") as f:
            json.dump({"name": "promises", "bed": {"n_bed": 200},
                       "run": {"n_rods": 8, "t_end_T": 12, "contact_sample_per_rod": 6, "trace_rods": 3},
                       "grid": {"R": [7], "Lstar": [0.43], "n": "auto", "seeds": [1]},
                       "tasks": [{"R": 5, "A": 5, "n": 5, "seed": 2},
                                 {"R": 7, "A": 3.01, "n": 5, "seed": 1, "run": {"t_end_T": 6}},
                                 {"R": 7, "A": 3.01, "n": 5, "seed": 4, "run": {"dt_fraction": 3.0}}]}, f)
        cls.path = os.path.join(cls.dir, "promises.h5")
        r = cu.sweep(2, spec, cls.path)
        assert r.returncode == 4, (r.returncode, r.stderr)  # finished, one task failed

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_contacts_are_the_used_rows_of_each_slot(self):
        s = H5Store(self.path)
        try:
            padded = 0
            n_tasks = len(s.tasks["n_rods"])
            for row in range(n_tasks):
                ro, nr = int(s.tasks["rod_offset"][row]), int(s.tasks["n_rods"][row])
                counts = s.f["rods/contact_count"][ro:ro + nr]
                cs = int(s.tasks["contact_capacity"][row]) // nr
                padded += int(np.sum(counts < cs))
                pts = s.contacts(row)
                self.assertEqual(pts.shape, (int(counts.sum()), 3), "task row %d" % row)
                self.assertTrue(np.all(np.isfinite(pts)), "task row %d holds padding" % row)
                # Unit vectors (docs/store_layout.md), in rod order: rod k's first rows.
                np.testing.assert_allclose(np.linalg.norm(pts, axis=1), 1.0, atol=1e-5)
                o = int(s.f["tasks/contact_offset"][row])
                want = [s.f["contacts/points"][o + k * cs:o + k * cs + counts[k]] for k in range(nr)]
                np.testing.assert_array_equal(pts, np.concatenate(want) if want else pts)
                self.assertEqual(int(s.f["tasks/contact_count"][row]), int(counts.sum()))
            # The check above means something only where a slot has padding to leak.
            self.assertGreater(padded, 0)
            self.assertGreater(sum(len(s.contacts(r)) for r in range(n_tasks)), 0)
        finally:
            s.close()

    def test_unused_rows_of_a_slot_are_nan(self):
        with h5py.File(self.path, "r") as f:
            T = f["tasks"]
            for row in range(len(T["n_rods"])):
                ro, nr = int(T["rod_offset"][row]), int(T["n_rods"][row])
                cs = int(T["contact_capacity"][row]) // nr
                o = int(T["contact_offset"][row])
                for k, c in enumerate(f["rods/contact_count"][ro:ro + nr]):
                    slot = f["contacts/points"][o + k * cs:o + (k + 1) * cs]
                    self.assertTrue(np.all(np.isfinite(slot[:c])))
                    self.assertTrue(np.all(np.isnan(slot[c:])))

    def test_the_failed_task_is_recorded_with_its_reason_and_the_others_done(self):
        st = cu.status(self.path)
        self.assertEqual((st["done"], st["failed"], st["pending"], st["corrupt"]), (3, 1, 0, 0))
        failed = [t for t in st["tasks"] if t["state"] == "failed"]
        self.assertEqual(len(failed), 1)
        self.assertNotEqual(failed[0]["detail"], "")
        with h5py.File(self.path, "r") as f:
            row = failed[0]["row"]
            self.assertLess(int(f["tasks/rods_done"][row]), int(f["tasks/n_rods"][row]))
            self.assertEqual(int(f["tasks/status"][row]), 2)

    def test_package_rows_are_the_tasks_rods_and_samples(self):
        with h5py.File(self.path, "r") as f:
            T = {k: f["tasks"][k][()] for k in ("n_rods", "rods_done", "n_samples", "rod_offset")}
            max_samples = f["traj/z_d_L"].shape[1]
        self.assertGreater(len(set(T["n_samples"].tolist())), 1)  # some rows have padding
        self.assertLess(int(T["n_samples"].min()), max_samples)
        s = H5Store(self.path)
        S = rodperc.open_store(self.path)
        try:
            for row in range(len(T["n_rods"])):
                nr, done, ns = int(T["n_rods"][row]), int(T["rods_done"][row]), int(T["n_samples"][row])
                z = s.traj(row)
                self.assertEqual(z.shape, (nr, ns), "task row %d" % row)
                self.assertTrue(np.all(np.isfinite(z[:done])), "task row %d" % row)
                self.assertEqual(s.traj(row, rods=[0, nr - 1]).shape, (2, ns))
                R = S.rods(row)
                self.assertEqual(len(R), nr)
                self.assertEqual(int(R.has_result.sum()), done, "task row %d" % row)
                self.assertEqual(list(R.rod), list(range(nr)))
                D = S.trajectories(row)
                self.assertEqual(len(D), nr * ns)
                self.assertEqual(int(D["sample"].max()), ns - 1)
            self.assertEqual(len(S.rods()), int(T["n_rods"].sum()))
        finally:
            S.close()
            s.close()

    def test_task_sums_are_the_rods_partials_in_rod_order(self):
        with h5py.File(self.path, "r") as f:
            T = f["tasks"]
            names = [k for k in f["rods"].keys() if k.startswith("perc_")]
            self.assertGreater(len(names), 8)
            for row in range(len(T["n_rods"])):
                # A failed task's sums are over the rods it finished (the rest is padding).
                ro, nr = int(T["rod_offset"][row]), int(T["rods_done"][row])
                if nr == 0:
                    continue
                for name in names:
                    rods = f["rods/" + name][ro:ro + nr]
                    total = np.zeros_like(rods[0])
                    for k in range(nr):  # 0 + rod 0 + rod 1 + ...: the order fixes the bits
                        total = total + rods[k]
                    task = f["perc/" + name[len("perc_"):]][row]
                    self.assertEqual(np.asarray(task).tobytes(), np.asarray(total).tobytes(),
                                     "task row %d, %s" % (row, name))
                self.assertEqual(int(T["trapped"][row]), int(f["rods/trapped"][ro:ro + nr].sum()))
                self.assertTrue(np.all(f["rods/checksum"][ro:ro + nr] != 0))

    def test_the_checksum_covers_the_sign_of_the_last_sum_and_the_last_rods_arrest(self):
        work = os.path.join(self.dir, "flip.h5")
        with h5py.File(self.path, "r") as f:
            row = int(np.argmax(f["tasks/trapped"][()]))  # a task with arrests
            ro, nr = int(f["tasks/rod_offset"][row]), int(f["tasks/n_rods"][row])
        # The last sum of the schema's /perc and one before it, and the last rod's arrest.
        for dset, at in (("perc/Erot2_sum", row), ("perc/v4_sum_V4", row),
                         ("rods/arrest_time_T", ro + nr - 1)):
            shutil.copyfile(self.path, work)
            with h5py.File(work, "r+") as f:
                d = f[dset]
                v = d[at]
                self.assertNotEqual(np.asarray(v).ravel()[-1], 0.0)
                flipped = np.array(v, copy=True)
                flipped.ravel()[-1] = -flipped.ravel()[-1]  # the sign: the element's last byte
                d[at] = flipped
            st = cu.status(work)
            self.assertEqual(st["tasks"][row]["state"], "corrupt", dset)
            self.assertEqual(st["corrupt"], 1, dset)
            with h5py.File(work, "r+") as f:
                f[dset][at] = v
            self.assertEqual(cu.status(work)["tasks"][row]["state"], "done", dset)


class RankLimit(unittest.TestCase):
    """docs/errors.md: a sweep runs on at most one worker per rod, M + 1 ranks for M rods (more
    workers than tasks is fine: tasks are split into blocks)."""

    def test_rods_plus_one_ranks_run_one_more_is_refused(self):
        d = cu.tmpdir()
        try:
            spec = os.path.join(d, "two_rods.json")
            with open(spec, "w") as f:
                json.dump({"name": "ranks", "bed": {"n_bed": 200}, "run": {"n_rods": 1, "t_end_T": 3},
                           "tasks": [{"R": 7, "A": 3.01, "n": 5, "seed": 1},
                                     {"R": 7, "A": 3.01, "n": 5, "seed": 2}]}, f)
            ok = os.path.join(d, "three.h5")
            r = cu.sweep(3, spec, ok)  # 2 workers for 2 rods
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(cu.status(ok)["done"], 2)
            refused = os.path.join(d, "four.h5")
            r = cu.sweep(4, spec, refused)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("4 ranks for 2 rods: use at most 3 ranks", r.stderr)
            self.assertFalse(os.path.exists(refused))
        finally:
            shutil.rmtree(d, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
