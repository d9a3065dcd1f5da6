"""The DEM against its bitwise reference: tests/data/dem_reference.h5 was written by rodperc 0.4.0
before the step became one template (sweep tests/data/dem_reference.json: frictionless and
frictional rods of n = 5 and 11, 480 rods, 334 of them trapped). Every width of today's step
(--dem-path scalar and each instruction set this CPU has) must give those rods byte for byte:
every dataset of /rods, /traj, /perc, /contacts and /trace, and the task table's physics columns.
A change that alters a frictionless or frictional result by one bit fails here; a deliberate
change of the physics must bump the store format and regenerate the reference."""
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

DATA = os.path.join(os.path.abspath(cu.SRC), "tests", "data")
GROUPS = ("rods", "traj", "perc", "contacts", "trace")
# Columns that say how or when a task ran, not what it computed.
NOT_PHYSICS = {"wall_s", "rank", "dem_lanes", "code_version", "finished_at", "started_at",
               "completion"}  # completion: a checksum over the record, wall time included


def cpu_flags():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    return set()


def datasets(f, group):
    out = {}
    f[group].visititems(lambda name, obj: out.__setitem__(name, obj[()])
                        if isinstance(obj, h5py.Dataset) else None)
    return out


class DemReference(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.ref = h5py.File(os.path.join(DATA, "dem_reference.h5"), "r")

    @classmethod
    def tearDownClass(cls):
        cls.ref.close()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def run_width(self, label, path, isa=None, rods_per_block=0):
        store = os.path.join(self.dir, label + ".h5")
        env = dict(cu.ENV)
        if isa:
            env["RODPERC_SIMD_ISA"] = isa
        spec = os.path.join(DATA, "dem_reference.json")
        cmd = [cu.BIN, "sweep", spec, "--store", store, "--dem-path", path]
        if rods_per_block:
            # The same sweep with its tasks run in blocks of rods by a master and two workers.
            with open(spec) as f:
                sweep = json.load(f)
            sweep["run"]["rods_per_block"] = rods_per_block
            spec = os.path.join(self.dir, label + ".json")
            with open(spec, "w") as f:
                json.dump(sweep, f)
            cmd = cu.mpirun_cmd(3, "sweep", spec, "--store", store, "--dem-path", path)
        r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
        self.assertEqual(r.returncode, 0, r.stderr)
        return h5py.File(store, "r")

    def check_same(self, label, path, isa=None, rods_per_block=0):
        with self.run_width(label, path, isa, rods_per_block) as f:
            self.assertEqual(f["tasks/n_rods"].shape, self.ref["tasks/n_rods"].shape)
            for group in GROUPS:
                ref, got = datasets(self.ref, group), datasets(f, group)
                self.assertEqual(sorted(ref), sorted(got), "%s: /%s" % (label, group))
                for name, a in ref.items():
                    b = got[name]
                    self.assertEqual(a.shape, b.shape, "%s: /%s/%s" % (label, group, name))
                    self.assertEqual(a.tobytes(), b.tobytes(),
                                     "%s: /%s/%s differs from the reference" % (label, group, name))
            for name, a in datasets(self.ref, "tasks").items():
                if name.split("/")[-1] in NOT_PHYSICS or a.dtype.kind in "OSU":
                    continue
                self.assertEqual(a.tobytes(), f["tasks"][name][()].tobytes(),
                                 "%s: /tasks/%s" % (label, name))
            return np.asarray(f["tasks/dem_lanes"])

    def test_reference_exercises_friction_and_traps(self):
        mu = self.ref["tasks/mu"][()]
        self.assertEqual(sorted(set(mu.tolist())), [0.0, 0.3])
        self.assertGreater(int(self.ref["rods/trapped"][()].sum()), 300)
        self.assertGreater(int(self.ref["rods/frozen"][()].sum()), 50)

    def test_scalar_step_is_the_reference(self):
        lanes = self.check_same("scalar", "scalar")
        self.assertTrue((lanes == 0).all())

    def test_tasks_run_in_blocks_are_the_reference(self):
        # Blocks of 17 rods (the last shorter), on two workers, combined: the same bytes.
        self.check_same("blocks", "simd", rods_per_block=17)

    def test_every_instruction_set_is_the_reference(self):
        flags = cpu_flags()
        ran = 0
        for isa, flag, width in (("sse2", "sse2", 2), ("avx2", "avx2", 4),
                                 ("avx512", "avx512f", 8)):
            if flag not in flags:
                continue
            lanes = self.check_same(isa, "simd", isa)
            self.assertTrue((lanes == width).all(), (isa, lanes))  # friction in lanes too
            ran += 1
        self.assertGreaterEqual(ran, 1)


if __name__ == "__main__":
    unittest.main()
