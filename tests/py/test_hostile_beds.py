"""Hostile beds: files that hold numbers but no bed, given to `rodperc bed --import/--export`,
`run --bed` and `pores` (docs/errors.md, "Bad input"). Each is refused with exit 2 and one line
on stderr that names the file and the reason, and leaves every file of its scratch directory
byte for byte as it was (and adds none); what is a bed but an awkward one (NaN pore sizes, a
large network) is computed without a raw library exception. Each case failed on the code
before these checks (rc 1 with a raw HDF5 or JSON message, rc 0 for a bed that is none, or no
estimate and no progress)."""
import hashlib
import math
import os
import random
import shutil
import subprocess
import tempfile
import unittest

import h5py
import numpy as np

BIN = os.path.abspath(os.environ.get("RODPERC_BIN", "build/rodperc"))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           HDF5_USE_FILE_LOCKING="FALSE")
TIMEOUT = 20  # seconds per command: no case here may take longer


def cubic(n, a, d):
    """n^3 spheres of diameter d on a simple cubic lattice of spacing a."""
    lines = ["box %r %r %r" % (n * a, n * a, n * a)]
    for i in range(n):
        for j in range(n):
            for k in range(n):
                lines.append("%r %r %r %r" % ((i + 0.5) * a, (j + 0.5) * a, -(k + 0.5) * a, d))
    return "\n".join(lines) + "\n"


def fcc(m, seed=1):
    """4 m^3 spheres of d_L on an FCC lattice of nearest-neighbour distance 1.05, jittered by
    at most 0.012 per coordinate (no two overlap)."""
    rng = random.Random(seed)
    a = math.sqrt(2) * 1.05
    lines = ["box %r %r %r" % (a * m, a * m, a * m)]
    for i in range(m):
        for j in range(m):
            for k in range(m):
                for b in ((0, 0, 0), (0, .5, .5), (.5, 0, .5), (.5, .5, 0)):
                    p = [(i + b[0]) * a, (j + b[1]) * a, -((k + b[2]) * a) - 1e-3]
                    lines.append(" ".join("%.6f" % (v + rng.uniform(-.012, .012)) for v in p))
    return "\n".join(lines) + "\n"


def extreme_polydisperse(seed=1):
    """A loose lattice of d_L spheres, each gap holding a sphere of 0.18 d_L ringed by twelve of
    0.0047 d_L that sink up to 0.0074 d_L into it (within --overlap-tol 0.01): some throats
    between them have no tangent circle, so their sizes, and the quantiles, are NaN."""
    rng = random.Random(seed)
    a, m = 1.5, 3
    L = a * m
    out = ["box %r %r %r" % (L, L, L)]
    for i in range(m):
        for j in range(m):
            for k in range(m):
                out.append("%r %r %r 1.0" % (i * a + 0.3, j * a + 0.3, -(k * a + 0.3)))
                cx, cy, cz = i * a + 0.3 + a / 2, j * a + 0.3 + a / 2, -(k * a + 0.3 + a / 2)
                out.append("%r %r %r 0.18" % (cx, cy, cz))
                for _ in range(12):
                    u = [rng.gauss(0, 1) for _ in range(3)]
                    n = math.sqrt(sum(x * x for x in u))
                    r = 0.09 + 0.0024 - 0.0074 * rng.random()
                    out.append("%r %r %r 0.0047" % (cx + r * u[0] / n, cy + r * u[1] / n, cz + r * u[2] / n))
    return "\n".join(out) + "\n"


class HostileBeds(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="rodperc_hostile_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def path(self, name):
        return os.path.join(self.dir, name)

    def write(self, name, text):
        with open(self.path(name), "w") as f:
            f.write(text)
        return self.path(name)

    def digests(self):
        out = {}
        for root, _, files in os.walk(self.dir):
            for f in files:
                p = os.path.join(root, f)
                with open(p, "rb") as fh:
                    out[os.path.relpath(p, self.dir)] = hashlib.sha256(fh.read()).hexdigest()
        return out

    def cli(self, *args, env=None):
        return subprocess.run([BIN, *args], env=dict(ENV, **(env or {})), capture_output=True,
                              text=True, timeout=TIMEOUT, cwd=self.dir, stdin=subprocess.DEVNULL)

    def assert_unchanged(self, before):
        self.assertEqual(self.digests(), before, "a file of the scratch directory changed or appeared")

    def assert_refused(self, args, *needles):
        """Exit 2, exactly one line on stderr (naming the file and the reason), no file touched."""
        before = self.digests()
        r = self.cli(*args)
        self.assertEqual(r.returncode, 2, "%s: %s" % (" ".join(args), r.stderr))
        lines = r.stderr.splitlines()
        self.assertEqual(len(lines), 1, r.stderr)
        self.assertTrue(lines[0].startswith("rodperc: "), r.stderr)
        for n in needles:
            self.assertIn(n, lines[0])
        self.assertNotIn("exception", lines[0])
        self.assertNotIn("HDF5", lines[0])
        self.assert_unchanged(before)
        return lines[0]

    def every_reader(self, bed):
        """The commands that read a bed from a file."""
        return [
            ["bed", "--import", bed, "--out", self.path("imported.h5")],
            ["run", "--bed", bed, "--R", "7", "--A", "1", "--n", "1", "--rods", "2", "--t-end", "1",
             "--quiet", "--out", self.path("run.h5")],
            ["pores", bed, "--trap-R", "6", "--walkers", "10"],
        ]

    # ---- a NaN quantile in the text output of pores ----

    def test_pores_prints_nan_quantiles(self):
        bed = self.write("poly.txt", extreme_polydisperse())
        before = self.digests()
        r = self.cli("pores", bed, "--overlap-tol", "0.01", "--trap-R", "6", "--walkers", "10")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("throat d/d_L: mean nan", r.stdout)
        self.assertNotIn("json", r.stderr)
        self.assertEqual([l for l in r.stderr.splitlines() if l.startswith("rodperc:")], [], r.stderr)
        self.assert_unchanged(before)

    # ---- a foreign HDF5 file given as a bed ----

    def test_foreign_hdf5_is_not_a_bed(self):
        for name, value in (("text.h5", "something"),             # h5py: variable-length UTF-8
                            ("ascii.h5", np.bytes_(b"something")),  # fixed-length ASCII
                            ("array.h5", ["a", "b"]),              # an array of strings
                            ("number.h5", 5)):
            with h5py.File(self.path(name), "w") as f:
                f.attrs["format"] = value
                f.create_dataset("x", data=[1.0])
            bed = self.path(name)
            for args in [["bed", "--export", bed, "--out", self.path("exported.txt")],
                         *self.every_reader(bed)]:
                self.assert_refused(args, name, "is not a rodperc bed or store")

    # ---- beds that import although they are none ----

    def test_overlapping_spheres_are_refused(self):
        # phi 3.6: every sphere d = 2 on a lattice of 1.05.
        bed = self.write("dense.txt", cubic(10, 1.05, 2.0))
        for args in self.every_reader(bed):
            self.assert_refused(args, "dense.txt:", "overlap by 0.95 d_L", "--allow-overlap")
        # Stated, the overlap is accepted.
        r = self.cli("bed", "--import", bed, "--out", self.path("dense.h5"), "--allow-overlap", "1")
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_beds_rodperc_builds_pass(self):
        # A bed built with the protocol, exported as text and imported again: every reader
        # takes it with the default tolerance.
        r = self.cli("bed", "--seed", "3", "--n-bed", "200", "--out", self.path("built.h5"), "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        r = self.cli("bed", "--export", self.path("built.h5"), "--out", self.path("built.txt"), "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        for bed in ("built.h5", "built.txt"):
            r = self.cli("pores", self.path(bed), "--trap-R", "6", "--walkers", "10")
            self.assertEqual(r.returncode, 0, r.stderr)
        r = self.cli("bed", "--import", self.path("built.txt"), "--out", self.path("again.h5"), "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_a_sphere_of_diameter_1e_300_is_refused(self):
        bed = self.write("dust.txt", "box 10 10 10\n1 1 -1\n3 3 -3 1e-300\n5 5 -5\n7 7 -7\n")
        for args in self.every_reader(bed):
            self.assert_refused(args, "dust.txt:3:", "diameter d = 1e-300", "at least 0.001 d_L")

    def test_a_sphere_at_x_1e300_is_refused(self):
        bed = self.write("far.txt", "box 10 10 10\n1e300 1 -1\n3 3 -3\n5 5 -5\n7 7 -7\n")
        for args in self.every_reader(bed):
            self.assert_refused(args, "far.txt:2:", "x = 1e+300", "outside [-10, 20)")

    # ---- degenerate geometry in pores ----

    def test_pores_on_coplanar_spheres(self):
        text = "box 12 12 40\n" + "".join("%r %r -1\n" % (i * 1.2 + 0.1, j * 1.2 + 0.1)
                                          for i in range(10) for j in range(10))
        bed = self.write("plane.txt", text)
        self.assert_refused(["pores", bed], "'%s'" % bed, "lie in one plane")

    def test_pores_on_collinear_spheres(self):
        text = "box 12 30 40\n" + "".join("%r 1 -1\n" % (i * 1.2 + 0.1) for i in range(10))
        bed = self.write("line.txt", text)
        self.assert_refused(["pores", bed], "'%s'" % bed, "lie on one line")

    def test_pores_on_too_few_spheres(self):
        bed = self.write("two.txt", "box 10 10 10\n1 1 -1\n3 3 -3\n")
        self.assert_refused(["pores", bed], "'%s'" % bed, "at least 4")

    # ---- a large bed: an estimate up front, then progress ----

    def test_pores_estimates_and_reports_progress(self):
        # 10^6 spheres take minutes; the same lines on 2916 spheres, progress every report.
        bed = self.write("fcc.txt", fcc(9))
        before = self.digests()
        r = self.cli("pores", bed, "--trap-R", "6,6.5", "--walkers", "100",
                     env={"RODPERC_PROGRESS_INTERVAL_S": "0"})
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = r.stderr.splitlines()
        self.assertRegex(lines[0], r"^rodperc pores: .*fcc\.txt \(bed [0-9a-f]+\): 2916 spheres, "
                                   r"about \d+ s and \d+ MB \(estimated\)$")
        progress = [l for l in lines[1:] if l.startswith("rodperc pores: ")]
        self.assertTrue(any("tetrahedralising, 100%" in l for l in progress), r.stderr)
        self.assertTrue(any("downward walks, 50%" in l for l in progress), r.stderr)
        self.assertEqual(len(progress), len(lines) - 1, r.stderr)
        # Without the test interval (10 s) a bed this small prints the estimate only.
        r = self.cli("pores", bed, "--trap-R", "6", "--walkers", "100")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(r.stderr.splitlines()), 1, r.stderr)
        self.assert_unchanged(before)


if __name__ == "__main__":
    unittest.main()
