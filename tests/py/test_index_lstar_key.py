"""One L* rule: /index holds the (R, L*) keys of /tasks bit for bit, so a join of the two on
equality meets every row (A / R recomputed is not the stored key: at R = 3.3, L* = 2.9 it is
2.9000000000000004, at R = 7, L* = 0.54 it is 0.5399999999999999); and a sweep's range and
`rodperc pores --trap-R` expand to the same R."""
import json
import os
import shutil
import sys
import unittest

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402

# Points whose A / R differs from the stored key (checked below, so the test keeps its teeth),
# a sphere (A = 1: 1 / 6.1 has more than 12 digits) and a point where they agree.
SWEEP = {
    "name": "lstar_key",
    "bed": {"n_bed": 200},
    "run": {"n_rods": 4, "t_end_T": 3},
    "grid": [
        {"R": [3.3], "Lstar": [2.9, 0.57], "n": "auto", "seeds": [1]},
        {"R": [7], "Lstar": [0.54, 0.43], "n": "auto", "seeds": [1]},
        {"R": [6.1], "A": [1], "n": "auto", "seeds": [1]},
    ],
}


def rows(g, *cols):
    return list(zip(*(g[c][()].tolist() for c in cols)))


class LstarKeyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.spec = os.path.join(cls.dir, "lstar.json")
        with open(cls.spec, "w") as f:
            json.dump(SWEEP, f)
        cls.store = os.path.join(cls.dir, "lstar.h5")
        r = cu.sweep(2, cls.spec, cls.store, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
        r = cu.run([cu.BIN, "index", cls.store], timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_the_grid_has_points_where_A_over_R_is_not_the_key(self):
        with h5py.File(self.store, "r") as f:
            T = f["tasks"]
            R, A, L = T["R"][()], T["A"][()], T["Lstar"][()]
        k = int(np.flatnonzero((R == 3.3) & (L == 2.9))[0])
        self.assertNotEqual(A[k] / R[k], L[k])  # 2.9000000000000004
        self.assertGreaterEqual(int(np.sum(A / R != L)), 3)

    def test_every_index_row_joins_tasks_on_equality(self):
        with h5py.File(self.store, "r") as f:
            T = f["tasks"]
            keys = set(rows(T, "R", "Lstar", "mu"))
            keys_n = set(rows(T, "R", "Lstar", "n", "mu"))
            by_row = {i: k for i, k in enumerate(rows(T, "R", "Lstar", "n", "mu"))}
            idx = f["index"]
            for name in ("tasks", "groups_n", "groups"):
                g = idx[name]
                self.assertGreater(g["R"].shape[0], 0, name)
                for key in rows(g, "R", "Lstar", "mu"):
                    self.assertIn(key, keys, "/index/%s row %r has no /tasks row with its (R, L*, mu)"
                                  % (name, key))
            for key in rows(idx["groups_n"], "R", "Lstar", "n", "mu"):
                self.assertIn(key, keys_n)
            for row, *key in rows(idx["tasks"], "row", "R", "Lstar", "n", "mu"):
                self.assertEqual(tuple(key), by_row[row])
            # Nothing merged: one groups row per (R, L*, mu) of the tasks.
            self.assertEqual(sorted(rows(idx["groups"], "R", "Lstar", "mu")), sorted(keys))
            self.assertIn(2.9, idx["groups"]["Lstar"][()].tolist())
            self.assertTrue(set(idx["critical"]["R"][()].tolist()) <= {k[0] for k in keys})

    def test_pores_trap_R_is_the_sweep_range(self):
        # sphere_threshold.json's own range and one from a threshold written in full.
        with open(cu.sweep_file("sphere_threshold.json")) as f:
            ranges = [json.load(f)["grid"]["R"], {"from": 6.464101615137754, "to": 7.0, "step": 0.1}]
        for rng in ranges:
            spec = os.path.join(self.dir, "range.json")
            with open(spec, "w") as f:
                json.dump({"grid": {"R": rng, "A": [1], "n": [1], "seeds": [1]}}, f)
            man = os.path.join(self.dir, "range_manifest.json")
            if os.path.exists(man):
                os.remove(man)
            r = cu.run([cu.BIN, "plan", spec, "--manifest", man, "--rate", "1"])
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(man) as f:
                sweep_R = [t["R"] for t in json.load(f)["tasks"]]
            arg = "%r:%r:%r" % (rng["from"], rng["to"], rng["step"])
            r = cu.run([cu.BIN, "pores", self.store, "--json", "--trap-R", arg, "--walkers", "3"], timeout=300)
            self.assertEqual(r.returncode, 0, r.stderr)
            pores_R = [e["R"] for e in json.loads(r.stdout)[0]["trapping"]["by_R"]]
            self.assertEqual(pores_R, sweep_R, arg)


if __name__ == "__main__":
    unittest.main()
