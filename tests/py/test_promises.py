"""The store's promises (docs/store_layout.md) checked on a real campaign store, each where it can
break: the contact points the package returns are exactly the used rows of each rod's slot (as
many as the rods' contact counts say, none of the NaN padding); a task's /perc sums are its
rods' partial sums added in rod order; the per-task counts are those of its rods; and the
completion checksum covers the sign byte of a task's last /perc sum and of its last rod's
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
        # Rods that trap (contact points in some slots, not all full) and rods that pass.
        with open(spec, "w") as f:
            json.dump({"name": "promises", "bed": {"n_bed": 200},
                       "run": {"n_rods": 8, "t_end_T": 12, "contact_sample_per_rod": 6},
                       "grid": {"R": [7], "Lstar": [0.43], "n": "auto", "seeds": [1]},
                       "tasks": [{"R": 5, "A": 5, "n": 5, "seed": 2}]}, f)
        cls.path = os.path.join(cls.dir, "promises.h5")
        r = cu.sweep(2, spec, cls.path)
        assert r.returncode == 0, r.stderr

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

    def test_task_sums_are_the_rods_partials_in_rod_order(self):
        with h5py.File(self.path, "r") as f:
            T = f["tasks"]
            names = [k for k in f["rods"].keys() if k.startswith("perc_")]
            self.assertGreater(len(names), 8)
            for row in range(len(T["n_rods"])):
                ro, nr = int(T["rod_offset"][row]), int(T["n_rods"][row])
                for name in names:
                    rods = f["rods/" + name][ro:ro + nr]
                    total = np.zeros_like(rods[0])
                    for k in range(nr):  # 0 + rod 0 + rod 1 + ...: the order fixes the bits
                        total = total + rods[k]
                    task = f["perc/" + name[len("perc_"):]][row]
                    self.assertEqual(np.asarray(task).tobytes(), np.asarray(total).tobytes(),
                                     "task row %d, %s" % (row, name))
                self.assertEqual(int(T["trapped"][row]), int(f["rods/trapped"][ro:ro + nr].sum()))
                self.assertEqual(int(T["rods_done"][row]), nr)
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


if __name__ == "__main__":
    unittest.main()
