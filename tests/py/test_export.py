"""rodperc export: the VTK XML files parse with xml.etree and hold the bed's spheres and every rod
(as its constituent spheres), a ParaView collection lists every frame, t = 0 is the exact initial
state, and a multi-task store needs --task (id or row)."""
import glob
import os
import shutil
import sys
import unittest
import xml.etree.ElementTree as ET

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402


def piece(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "PolyData", path
    return root, root.find("PolyData/Piece")


def arrays(node):
    return {e.get("Name"): np.array(e.text.split(), dtype=float) for e in node.findall("DataArray")}


class ExportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.bed = os.path.join(cls.dir, "bed.h5")
        r = cu.run([cu.BIN, "bed", "--seed", "3", "--n-bed", "150", "--out", cls.bed, "--quiet"])
        assert r.returncode == 0, r.stderr
        cls.rod = os.path.join(cls.dir, "rod.h5")
        # Not traced: the reconstruction of untraced rods (test_export_vtk.py checks traced ones).
        r = cu.run([cu.BIN, "run", "--R", "7", "--Lstar", "0.43", "--n", "5", "--seed", "1", "--rods", "7",
                    "--t-end", "2", "--trace-rods", "0", "--bed", cls.bed, "--out", cls.rod, "--quiet"])
        assert r.returncode == 0, r.stderr
        cls.sphere = os.path.join(cls.dir, "sphere.h5")
        r = cu.run([cu.BIN, "run", "--R", "7", "--A", "1", "--n", "1", "--seed", "2", "--rods", "4",
                    "--t-end", "1", "--bed", cls.bed, "--out", cls.sphere, "--quiet"])
        assert r.returncode == 0, r.stderr

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def export(self, store, name, *extra):
        out = os.path.join(self.dir, name)
        r = cu.run([cu.BIN, "export", store, "--vtk", out, *extra])
        self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
        return out, r.stdout

    def test_rods_as_constituent_spheres(self):
        out, msg = self.export(self.rod, "vtk_rod", "--every", "5")
        self.assertIn("reconstructed", msg)
        with h5py.File(self.rod, "r") as f:
            ns = int(f["tasks/n_samples"][0])
            l = float(f["tasks/l_d_L"][0])
            dS = float(f["tasks/d_S_d_L"][0])
            z_traj = f["traj/z_d_L"][0:7, :ns]
        _, bp = piece(os.path.join(out, "bed.vtp"))
        self.assertEqual(int(bp.get("NumberOfPoints")), 150)
        self.assertEqual(int(bp.get("NumberOfVerts")), 150)
        pts = arrays(bp.find("Points"))["Points"].reshape(-1, 3)
        self.assertEqual(pts.shape, (150, 3))
        self.assertTrue(np.allclose(arrays(bp.find("PointData"))["diameter"], 1.0))
        frames = sorted(glob.glob(os.path.join(out, "rods_*.vtp")))
        self.assertEqual(len(frames), len(range(0, ns, 5)))
        for k, fr in enumerate(frames):
            root, p = piece(fr)
            self.assertEqual(int(p.get("NumberOfPoints")), 7 * 5)
            self.assertEqual(int(p.get("NumberOfLines")), 7)
            cd = arrays(p.find("CellData"))
            self.assertEqual(len(cd["rod"]), 7)
            self.assertTrue(np.allclose(arrays(p.find("PointData"))["diameter"], dS))
            lines = arrays(p.find("Lines"))
            self.assertEqual(list(lines["offsets"].astype(int)), [5 * (i + 1) for i in range(7)])
            xyz = arrays(p.find("Points"))["Points"].reshape(7, 5, 3)
            # The stored height of the centre is exact at every frame; the rod keeps its length.
            j = 5 * k
            self.assertTrue(np.allclose(xyz[:, :, 2].mean(axis=1), z_traj[:, j], atol=2e-6))
            ends = np.linalg.norm(xyz[:, -1] - xyz[:, 0], axis=1)
            self.assertTrue(np.allclose(ends + dS, l, atol=1e-6))
            t = arrays(root.find("PolyData/FieldData"))["TimeValue"][0]
            if k == 0:
                self.assertEqual(t, 0.0)
                # t = 0: the initial state, centres at z = d_L + l/2.
                self.assertTrue(np.allclose(xyz[:, :, 2].mean(axis=1), 1 + l / 2, atol=1e-6))
                self.assertTrue(np.all(cd["xy_exact"] == 1))
        col = ET.parse(os.path.join(out, "task.pvd")).getroot()
        self.assertEqual(col.get("type"), "Collection")
        ds = col.findall("Collection/DataSet")
        self.assertEqual(len(ds), 2 * len(frames))  # the bed and the rods at every time
        for d in ds:
            self.assertTrue(os.path.isfile(os.path.join(out, d.get("file"))), d.get("file"))
        self.assertEqual(len(ET.parse(os.path.join(out, "rods.pvd")).getroot().findall("Collection/DataSet")),
                         len(frames))
        self.assertTrue(os.path.getsize(os.path.join(out, "README.txt")) > 0)

    def test_spheres_are_vertices(self):
        out, _ = self.export(self.sphere, "vtk_sphere", "--frames", "3")
        frames = sorted(glob.glob(os.path.join(out, "rods_*.vtp")))
        self.assertEqual(len(frames), 3)
        _, p = piece(frames[-1])
        self.assertEqual(int(p.get("NumberOfPoints")), 4)
        self.assertEqual(int(p.get("NumberOfVerts")), 4)
        self.assertEqual(int(p.get("NumberOfLines")), 0)

    def test_frames_is_exact(self):
        # --frames N gives N frames, the first and last sample included, evenly spaced; all samples when there are
        # fewer (a stride rounded up would give 19 for 20).
        with h5py.File(self.rod, "r") as f:
            ns = int(f["tasks/n_samples"][0])
        for n in (2, 7, 20, ns - 1, ns, ns + 5):
            out, _ = self.export(self.rod, "frames_%d" % n, "--frames", str(n))
            frames = sorted(glob.glob(os.path.join(out, "rods_*.vtp")))
            self.assertEqual(len(frames), min(n, ns), n)
            idx = [int(os.path.basename(x)[5:10]) for x in frames]
            self.assertEqual(idx[0], 0)
            self.assertEqual(idx[-1], ns - 1)
            steps = np.diff(idx)
            self.assertLessEqual(steps.max() - steps.min(), 1, idx)

    def test_multi_task_store_needs_task(self):
        store = os.path.join(self.dir, "tiny.h5")
        r = cu.sweep(2, cu.sweep_file("tiny.json"), store)
        self.assertEqual(r.returncode, 0, r.stderr)
        r = cu.run([cu.BIN, "export", store, "--vtk", os.path.join(self.dir, "x")])
        self.assertEqual(r.returncode, 2)
        self.assertIn("--task", r.stderr)
        with h5py.File(store, "r") as f:
            ids = [x.decode().rstrip("\0") for x in f["tasks/id"][()]]
            n = [int(x) for x in f["tasks/n"][()]]
            rods = [int(x) for x in f["tasks/n_rods"][()]]
        out, _ = self.export(store, "by_row", "--task", "1", "--frames", "2")
        _, p = piece(sorted(glob.glob(os.path.join(out, "rods_*.vtp")))[0])
        self.assertEqual(int(p.get("NumberOfPoints")), rods[1] * n[1])
        out, _ = self.export(store, "by_id", "--task", ids[1], "--frames", "2")
        _, q = piece(sorted(glob.glob(os.path.join(out, "rods_*.vtp")))[0])
        self.assertEqual(q.get("NumberOfPoints"), p.get("NumberOfPoints"))
        r = cu.run([cu.BIN, "export", store, "--task", "nosuchtask", "--vtk", os.path.join(self.dir, "y")])
        self.assertEqual(r.returncode, 2)


if __name__ == "__main__":
    unittest.main()
