"""rodperc export read back by VTK's own XML reader (Debian's python3-vtk9): the parts that
task.pvd lists open with vtkXMLPolyDataReader; traced rods are drawn at the stored state at
every frame (constituent centres at (x, y, z) + s_k u of /trace and /traj) and no constituent
sits deeper inside a bed sphere (periodic images in x, y) than contact overlaps allow; rods
that are not traced are flagged exact = 0 after t = 0, in the cell data and the file's comment.
"""
import os
import shutil
import sys
import unittest
import xml.etree.ElementTree as ET

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402

try:
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:  # scripts/setup.sh installs python3-vtk9
    vtk = None

RODS = 6


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise AssertionError("VTK cannot read %s (error %d)" % (path, r.GetErrorCode()))
    return r.GetOutput()


def cell_array(pd, name):
    a = pd.GetCellData().GetArray(name)
    assert a is not None, name
    return vtk_to_numpy(a)


@unittest.skipIf(vtk is None, "python3-vtk9 is not installed (scripts/setup.sh)")
class VtkReaderTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.bed = os.path.join(cls.dir, "bed.h5")
        r = cu.run([cu.BIN, "bed", "--seed", "3", "--n-bed", "300", "--out", cls.bed, "--quiet"])
        assert r.returncode == 0, r.stderr
        # rodperc run traces every rod by default; --trace-rods 2: rods 2.. are not traced.
        cls.all = os.path.join(cls.dir, "all.h5")
        cls.two = os.path.join(cls.dir, "two.h5")
        for out, extra in ((cls.all, []), (cls.two, ["--trace-rods", "2"])):
            r = cu.run([cu.BIN, "run", "--R", "7", "--Lstar", "0.71", "--n", "5", "--seed", "4", "--rods", str(RODS),
                        "--t-end", "8", "--bed", cls.bed, "--out", out, "--quiet", *extra])
            assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def export(self, store, name):
        out = os.path.join(self.dir, name)
        r = cu.run([cu.BIN, "export", store, "--vtk", out, "--every", "4"])
        self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
        return out, r.stdout

    def store(self, path):
        with h5py.File(path, "r") as f:
            T = f["tasks"]
            s = {k: T[k][0] for k in ("n_samples", "n_trace", "trace_rods", "n_rods", "d_S_d_L", "half_axis_d_L", "n",
                                     "sample_interval_T")}
            ns, nt = int(s["n_samples"]), int(s["n_trace"])
            s["z"] = f["traj/z_d_L"][0:RODS, :ns].astype(float)
            s["theta"] = f["traj/theta_deg"][0:RODS, :ns].astype(float)
            for k in ("x_d_L", "y_d_L", "ux", "uy", "uz"):
                s[k] = f["trace"][k][0:nt, :ns].astype(float)
            bed = f["beds"][T["bed_id"][0].decode().rstrip("\0")]
            s["bed_xyz"], s["bed_d"], s["box"] = bed["positions_d_L"][()], bed["diameters_d_L"][()], bed["box_d_L"][()]
            s["max_overlap_fraction"] = float(T["max_overlap_fraction"][0])
        return s

    def frames(self, out):
        """(time, bed file, rods file) of every time of task.pvd, opened as VTK does."""
        root = ET.parse(os.path.join(out, "task.pvd")).getroot()
        by_t = {}
        for d in root.findall("Collection/DataSet"):
            by_t.setdefault(float(d.get("timestep")), {})[d.get("part")] = os.path.join(out, d.get("file"))
        return [(t, p["0"], p["1"]) for t, p in sorted(by_t.items())]

    def test_traced_rods_are_exact_and_outside_the_bed_spheres(self):
        s = self.store(self.all)
        self.assertEqual(int(s["n_trace"]), RODS)  # rodperc run: all rods traced by default
        self.assertEqual(int(s["trace_rods"]), RODS)
        out, msg = self.export(self.all, "vtk_all")
        self.assertIn("all %d rods exact" % RODS, msg)
        n, dS, ha = int(s["n"]), float(s["d_S_d_L"]), float(s["half_axis_d_L"])
        offs = np.linspace(-ha, ha, n)
        frames = self.frames(out)
        ns = int(s["n_samples"])
        self.assertEqual(len(frames), len(range(0, ns, 4)))
        bed = read_vtp(frames[0][1])
        self.assertEqual(bed.GetNumberOfPoints(), len(s["bed_d"]))
        self.assertTrue(np.allclose(vtk_to_numpy(bed.GetPoints().GetData()), s["bed_xyz"], atol=1e-5))
        Lx, Ly, Lz = s["box"]
        worst, touching, drift = 0.0, 0, 0.0
        for k, (t, _, rods_file) in enumerate(frames):
            j = 4 * k
            self.assertAlmostEqual(t, j * float(s["sample_interval_T"]), places=5)
            self.assertAlmostEqual(vtk_to_numpy(read_vtp(rods_file).GetFieldData().GetArray("TimeValue"))[0], t, 5)
            pd = read_vtp(rods_file)
            self.assertEqual(pd.GetNumberOfPoints(), RODS * n)
            self.assertEqual(pd.GetNumberOfLines(), RODS)
            self.assertTrue(np.all(cell_array(pd, "exact") == 1))
            pts = vtk_to_numpy(pd.GetPoints().GetData()).reshape(RODS, n, 3)
            # Constituent centres at the stored state.
            c = np.stack([s["x_d_L"][:, j], s["y_d_L"][:, j], s["z"][:, j]], axis=1)
            u = np.stack([s["ux"][:, j], s["uy"][:, j], s["uz"][:, j]], axis=1)
            u /= np.linalg.norm(u, axis=1)[:, None]
            want = c[:, None, :] + offs[None, :, None] * u[:, None, :]
            np.testing.assert_allclose(pts, want, atol=2e-5, err_msg="frame %d" % j)
            # The axis seen by ParaView has the stored polar angle.
            axis = pts[:, -1] - pts[:, 0]
            if n > 1:
                cos_th = np.abs(axis[:, 2]) / np.linalg.norm(axis, axis=1)
                np.testing.assert_allclose(cos_th, np.cos(np.radians(s["theta"][:, j])), atol=1e-4)
            drift = max(drift, float(np.max(np.hypot(pts[:, :, 0].mean(axis=1) - s["x_d_L"][:, 0],
                                                      pts[:, :, 1].mean(axis=1) - s["y_d_L"][:, 0]))))
            # No constituent deep inside a bed sphere: overlap against every sphere and its
            # periodic images in x and y (rods above the bottom of the box only).
            p = pts.reshape(-1, 3)
            keep = p[:, 2] > -Lz + 1
            d = p[keep][:, None, :] - s["bed_xyz"][None, :, :]
            d[:, :, 0] -= Lx * np.round(d[:, :, 0] / Lx)
            d[:, :, 1] -= Ly * np.round(d[:, :, 1] / Ly)
            gap = np.linalg.norm(d, axis=2) - 0.5 * (dS + s["bed_d"][None, :])
            overlap = -gap.min(axis=1) / dS if gap.size else np.zeros(0)
            if overlap.size:
                worst = max(worst, float(overlap.max()))
                touching += int(np.sum(overlap > -0.02))
        print("largest overlap %.4f d_S, %d constituent-frames within 0.02 d_S of a sphere, drift %.3f d_L"
              % (worst, touching, drift))
        # Contacts overlap by well under a few percent of d_S (k_n = 1e5 dyn/cm); a rod drawn at
        # its initial x, y would pass through spheres.
        self.assertLess(worst, 0.03, "a constituent is %.3f d_S inside a bed sphere" % worst)
        self.assertGreater(touching, 0, "no frame has a rod touching the bed: the overlap check checked nothing")
        self.assertGreater(drift, 0.01, "the rods never moved sideways: x, y are not exercised")

    def test_untraced_rods_are_flagged(self):
        s = self.store(self.two)
        self.assertEqual(int(s["n_trace"]), 2)
        out, msg = self.export(self.two, "vtk_two")
        self.assertIn("rods 0..1 exact", msg)
        self.assertIn("rods 2..%d approximate" % (RODS - 1), msg)
        with open(os.path.join(out, "README.txt")) as fh:
            self.assertIn("rods 2..%d approximate" % (RODS - 1), fh.read())
        frames = self.frames(out)
        for k, (_, _, rods_file) in enumerate(frames):
            pd = read_vtp(rods_file)
            exact = cell_array(pd, "exact")
            rod = cell_array(pd, "rod")
            self.assertEqual(list(rod.astype(int)), list(range(RODS)))
            want = [1] * RODS if k == 0 else [1, 1] + [0] * (RODS - 2)  # t = 0 is exact for every rod
            self.assertEqual(list(exact.astype(int)), want, rods_file)
            self.assertEqual(vtk_to_numpy(pd.GetFieldData().GetArray("traced_rods"))[0], 2)
            with open(rods_file) as fh:
                head = fh.read(600)
            self.assertIn("<!-- rods 0..1 exact (traced); rods 2..%d approximate" % (RODS - 1), head)
        # The traced rods are drawn as in the fully traced store (same rods, same states).
        a = read_vtp(os.path.join(self.export(self.all, "vtk_all2")[0], os.path.basename(frames[-1][2])))
        b = read_vtp(frames[-1][2])
        pa = vtk_to_numpy(a.GetPoints().GetData())[: 2 * int(s["n"])]
        pb = vtk_to_numpy(b.GetPoints().GetData())[: 2 * int(s["n"])]
        np.testing.assert_array_equal(pa, pb)


if __name__ == "__main__":
    unittest.main(verbosity=2)
