"""Bit-identical results for the same sweep at -n 1, 2, 3 and 5, and no duplicates."""
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402


class Determinism(unittest.TestCase):
    def test_same_results_at_every_rank_count(self):
        d = cu.tmpdir()
        stores = {}
        for n in (2, 3, 5, 1):
            path = os.path.join(d, "n%d.h5" % n)
            r = cu.sweep(n, cu.sweep_file("tiny.json"), path)
            self.assertEqual(r.returncode, 0, r.stderr)
            st = cu.status(path)
            self.assertEqual(st["done"], st["total"])
            self.assertEqual(st["pending"] + st["failed"] + st["corrupt"], 0)
            for t in st["tasks"]:
                self.assertEqual(t["attempts"], 1, t)  # every task ran exactly once
            stores[n] = cu.datasets(path)
        ref = stores[2]
        self.assertGreater(len(ref), 40)
        for n in (3, 5, 1):
            self.assertEqual(sorted(stores[n]), sorted(ref))
            for name in ref:
                self.assertEqual(stores[n][name], ref[name], "%s differs at -n %d" % (name, n))

    def test_master_and_worker_ranks_differ(self):
        # The rank that wrote each task is recorded (not hashed): with 3 ranks, workers 1 and 2.
        d = cu.tmpdir()
        path = os.path.join(d, "ranks.h5")
        self.assertEqual(cu.sweep(3, cu.sweep_file("tiny.json"), path).returncode, 0)
        import h5py
        with h5py.File(path, "r") as f:
            ranks = set(int(x) for x in f["/tasks/rank"][()])
        self.assertTrue(ranks <= {1, 2}, ranks)


if __name__ == "__main__":
    unittest.main(verbosity=2)
