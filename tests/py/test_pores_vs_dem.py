"""scripts/pores_vs_dem.py and the two pore-network figures on a small real store: a sphere task
(rodperc run), rodperc index, rodperc pores --write. The table has the task's R with the DEM's
trapped fraction beside the bed's R_perc and the walk's prediction, and both figures are written
as non-empty PNG and PDF. Without the pores group the script refuses with exit 2."""
import os
import shutil
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402

SCRIPT = os.path.join(cu.SRC, "scripts", "pores_vs_dem.py")
PY = "/usr/bin/python3"


class PoresVsDemTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.store = os.path.join(cls.dir, "one.h5")
        r = cu.run([cu.BIN, "run", "--R", "6", "--A", "1", "--n", "1", "--rods", "40", "--t-end", "6",
                    "--n-bed", "300", "--out", cls.store], timeout=300)
        assert r.returncode == 0, r.stderr
        r = cu.run([cu.BIN, "index", cls.store], timeout=300)
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def script(self, *args):
        return subprocess.run([PY, SCRIPT, self.store, *args], env=cu.ENV, capture_output=True, text=True,
                              timeout=300)

    def test_table_and_figures(self):
        r = self.script()
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("rodperc pores", r.stderr)
        w = cu.run([cu.BIN, "pores", self.store, "--write", "--trap-R", "5.5:6.5:0.5", "--walkers", "300"])
        self.assertEqual(w.returncode, 0, w.stderr)
        out = os.path.join(self.dir, "figs")
        r = self.script("--out", out, "--markdown")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        row = [ln for ln in r.stdout.splitlines() if ln.startswith("| 6.00 |")]
        self.assertEqual(len(row), 1, r.stdout)
        cells = [c.strip() for c in row[0].strip("|").split("|")]
        # The walk at R = 6 has a prediction (a fraction in [0, 1]), the bed an R_perc below R_t.
        self.assertTrue(0.0 <= float(cells[7].split("+-")[0]) <= 1.0, row)
        lo, hi = (float(x) for x in cells[6].split("-"))
        self.assertTrue(1.5 < lo <= hi < 6.464, row)
        for fid in ("figP1_throat_sizes", "figP2_trapping_predicted"):
            for ext in ("png", "pdf"):
                p = os.path.join(out, fid + "." + ext)
                self.assertTrue(os.path.getsize(p) > 1000, p)


if __name__ == "__main__":
    unittest.main()
