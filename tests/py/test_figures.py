"""analysis/figures.py on a small real campaign: rodperc sweep (mpirun -n 3) with trapping and
passing rods, an n series and two R, then rodperc index, then the figures. Every figure written is
a non-empty valid PNG and PDF, every other one is listed with a reason (stdout and
unsupported.txt), and together they are all of the figures. Without an index the figures that need
it are listed as unsupported, not skipped."""
import json
import os
import shutil
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402

FIGURES = os.path.join(cu.SRC, "analysis", "figures.py")
PY = "/usr/bin/python3"

SWEEP = {
    "rodperc_sweep": 1,
    "name": "figures-test",
    "description": "test_figures.py: small beds, trapping (L* = 1) and passing (L* = 0.43) rods at R = 7 and 8, "
                   "an n series, spheres at R = 6",
    "bed": {"n_bed": 300},
    "run": {"n_rods": 40, "t_end_T": 24, "sample_dt_T": 0.1},
    "grid": [
        {"R": [7], "Lstar": [0.43, 1.0], "n": "auto", "seeds": {"count": 2}},
        {"R": [8], "Lstar": [0.43, 1.0], "n": "auto", "seeds": [1]},
        {"R": [7], "Lstar": [0.43], "n": [4, 8], "seeds": [1]},
    ],
    "tasks": [{"R": 6, "A": 1, "n": 1, "seed": 1}],
}


def read(path):
    with open(path) as fh:
        return fh.read()


def run_figures(store, out, *extra):
    env = dict(cu.ENV, RODPERC_BIN=cu.BIN)
    return subprocess.run([PY, FIGURES, store, "--out", out, "--rodperc", cu.BIN, *extra], env=env,
                          capture_output=True, text=True, timeout=300)


def campaign(spec):
    """A fresh directory and the store of `spec` swept into it at -n 3."""
    d = cu.tmpdir()
    sweep = os.path.join(d, "sweep.json")
    with open(sweep, "w") as fh:
        json.dump(spec, fh)
    store = os.path.join(d, "campaign.h5")
    r = cu.sweep(3, sweep, store, timeout=300)
    assert r.returncode == 0, r.stderr
    return d, store


def all_ids():
    sys.path.insert(0, os.path.join(cu.SRC, "analysis"))
    import figures  # noqa: E402
    return [f for f, _, _ in figures.FIGURES]


class FiguresTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir, cls.store = campaign(SWEEP)
        shutil.copy(cls.store, os.path.join(cls.dir, "unindexed.h5"))
        r = cu.run([cu.BIN, "index", cls.store, "--csv", os.path.join(cls.dir, "csv")])
        assert r.returncode == 0, r.stderr + r.stdout
        cls.index_out = r.stdout

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def check_outputs(self, out, stdout):
        written = [l.split("\t") for l in read(os.path.join(out, "figures.txt")).splitlines() if l]
        unsup = [l.split("\t") for l in read(os.path.join(out, "unsupported.txt")).splitlines() if l]
        for fid, _, files in written:
            for ext, magic in (("png", b"\x89PNG\r\n\x1a\n"), ("pdf", b"%PDF")):
                p = os.path.join(out, "%s.%s" % (fid, ext))
                self.assertTrue(os.path.isfile(p), p)
                self.assertGreater(os.path.getsize(p), 1000, p)
                with open(p, "rb") as fh:
                    self.assertEqual(fh.read(len(magic)), magic, p)
                self.assertIn(os.path.basename(p), files)
        for fid, what, why in unsup:
            self.assertTrue(why.strip(), fid)
            self.assertIn("unsupported %s" % fid, stdout)
            self.assertFalse(os.path.exists(os.path.join(out, fid + ".png")), fid)
        ids = [w[0] for w in written] + [u[0] for u in unsup]
        self.assertEqual(sorted(ids), sorted(all_ids()))
        return [w[0] for w in written], {u[0]: u[2] for u in unsup}

    def test_every_supported_figure_is_written(self):
        out = os.path.join(self.dir, "figures")
        r = run_figures(self.store, out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        written, unsup = self.check_outputs(out, r.stdout)
        # What this campaign supports for sure (trapped and passing rods, an n series, two R).
        for fid in ("fig01a_pore_throat", "fig01b_bed", "fig01c_g_of_r", "fig01d_rods", "fig02_trapped_fraction",
                    "fig03_phase_diagram", "fig07_zbar", "fig08_vp_vs_n", "fig09_vp_vs_A", "fig10_vp_vs_Lstar",
                    "fig11_vp_vs_A_fixed_Lstar", "fig12_Krot_Ktra", "fig13_orientation_percolating",
                    "fig14_Z_vs_Lstar", "fig15_contact_map", "fig16_contact_angle_percolating", "figS1_trapped_Z"):
            self.assertIn(fid, written, unsup.get(fid))

    def test_without_index_the_fits_are_listed_unsupported(self):
        out = os.path.join(self.dir, "figures_noindex")
        r = run_figures(os.path.join(self.dir, "unindexed.h5"), out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        written, unsup = self.check_outputs(out, r.stdout)
        self.assertIn("fig01c_g_of_r", written)
        self.assertIn("fig02_trapped_fraction", unsup)
        self.assertIn("rodperc index", unsup["fig02_trapped_fraction"])

    def test_index_tables_as_csv(self):
        groups = read(os.path.join(self.dir, "csv", "groups.csv")).splitlines()
        header = groups[0].split(",")
        for col in ("R", "Lstar", "trapped_fraction", "lambda_d_L", "lambda_err_d_L", "passing", "vp_V", "vp_err_V",
                    "vp_collapsed", "Z_mean_in_contact", "Krot_over_Ktra", "s_d_d_L", "lambda_reason"):
            self.assertIn(col, header)
        self.assertEqual(len(groups) - 1, 5)  # (7, 0.43), (7, 1), (8, 0.43), (8, 1), (6, 1/6)
        n_rows = read(os.path.join(self.dir, "csv", "groups_n.csv")).splitlines()
        self.assertEqual(len(n_rows) - 1, 7)  # (7, 0.43) at n = 4, 5, 8
        self.assertIn("index:", self.index_out)

    def test_every_index_dataset_is_documented(self):
        import h5py
        doc = read(os.path.join(cu.SRC, "docs", "index.md"))
        with h5py.File(self.store, "r") as f:
            g = f["index"]
            for a in g.attrs:
                self.assertIn("`%s`" % a, doc, "attribute %s of /index is not in docs/index.md" % a)
            for t in g:
                self.assertIn("`/index/%s`" % t, doc)
                for c in g[t]:
                    self.assertIn("`%s`" % c, doc, "/index/%s/%s is not in docs/index.md" % (t, c))


if __name__ == "__main__":
    unittest.main()


FRICTION_SWEEP = {
    "rodperc_sweep": 1,
    "name": "figures-friction-test",
    "description": "test_figures.py: a friction series, mu = 0 and 0.5 at R = 7, L* = 0.43 and 1",
    "bed": {"n_bed": 300},
    "run": {"n_rods": 40, "t_end_T": 16, "sample_dt_T": 0.1},
    "grid": {"R": [7], "Lstar": [0.43, 1.0], "n": "auto", "mu": [0, 0.5], "seeds": [1]},
}


class FrictionFiguresTest(unittest.TestCase):
    """A store with two friction coefficients: the index keeps them apart, the friction figures
    compare them, and --mu picks the one the paper's figures are drawn at."""

    @classmethod
    def setUpClass(cls):
        cls.dir, cls.store = campaign(FRICTION_SWEEP)
        r = cu.run([cu.BIN, "index", cls.store, "--csv", os.path.join(cls.dir, "csv")])
        assert r.returncode == 0, r.stderr + r.stdout

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_index_has_one_row_per_mu(self):
        lines = read(os.path.join(self.dir, "csv", "groups.csv")).splitlines()
        header = lines[0].split(",")
        rows = [l.split(",") for l in lines[1:]]
        keys = sorted((float(r[header.index("mu")]), float(r[header.index("Lstar")])) for r in rows)
        self.assertEqual(keys, [(0.0, 0.43), (0.0, 1.0), (0.5, 0.43), (0.5, 1.0)])
        for r in rows:
            self.assertEqual(int(r[header.index("tasks")]), 1)  # never pooled across mu
            self.assertEqual(int(r[header.index("rods")]), 40)
        crit = read(os.path.join(self.dir, "csv", "critical.csv")).splitlines()
        self.assertEqual(len(crit) - 1, 2)  # one per (R, mu)

    def test_friction_figures_and_the_mu_choice(self):
        out = os.path.join(self.dir, "figures")
        r = run_figures(self.store, out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        written = [l.split("\t")[0] for l in read(os.path.join(out, "figures.txt")).splitlines() if l]
        unsup = dict((l.split("\t")[0], l.split("\t")[2]) for l in read(os.path.join(out, "unsupported.txt"))
                     .splitlines() if l)
        for fid in ("figF1_friction_regime", "figF2_friction_lambda", "figF3_friction_vp",
                    "figF4_friction_orientation", "fig03_phase_diagram", "fig10_vp_vs_Lstar"):
            self.assertIn(fid, written, unsup.get(fid))
        # The paper's figures at mu = 0.5: drawn, at that mu.
        out5 = os.path.join(self.dir, "figures_mu05")
        r = run_figures(self.store, out5, "--mu", "0.5", "--only", "fig03_phase_diagram")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("fig03_phase_diagram", read(os.path.join(out5, "figures.txt")))
        self.assertIn("at mu = 0.5", r.stdout)
        # A mu the index does not have: one clear line, exit 2, nothing drawn.
        r = run_figures(self.store, os.path.join(self.dir, "figures_bad"), "--mu", "0.2")
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("no group at mu = 0.2", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "figures_bad")))
