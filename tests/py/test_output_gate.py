"""Every file rodperc writes goes through one gate, and the writer lock follows the file, not its
name. One test per case of docs/errors.md ("Output files", "One writer per store"): each is
refused (exit 2, or 1 for a store in use) with one line naming the file and the reason, and every
file that existed before is byte-identical afterwards (sha256 of the whole scratch folder). Each
case replaced or corrupted a store (or another file) on the code before the gate."""
import hashlib
import os
import subprocess
import sys
import time
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402
from safety_base import StoreSafetyBase, tmpfs, umount  # noqa: E402


def snapshot(folder):
    """{relative path: sha256 or 'link -> target'} of everything under `folder`."""
    out = {}
    for root, dirs, files in os.walk(folder):
        for name in files + [d for d in dirs if os.path.islink(os.path.join(root, d))]:
            p = os.path.join(root, name)
            rel = os.path.relpath(p, folder)
            if os.path.islink(p):
                out[rel] = "link -> " + os.readlink(p)
            else:
                with open(p, "rb") as f:
                    out[rel] = hashlib.sha256(f.read()).hexdigest()
    return out


class OutputGate(StoreSafetyBase):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        with h5py.File(cls.ref, "r") as f:
            ids = [x.decode() if isinstance(x, bytes) else x for x in f["beds/ids"][()]]
        cls.bed_txt = os.path.join(cls.dir, "bed.txt")
        r = cu.run([cu.BIN, "bed", "--export", cls.ref, "--bed-id", ids[0], "--format", "text",
                    "--out", cls.bed_txt, "--quiet"])
        assert r.returncode == 0, r.stderr
        cls.one = os.path.join(cls.dir, "one.h5")
        r = cu.run([cu.BIN, "run", "--bed", cls.bed_txt, "--R", "7", "--Lstar", "0.43", "--n", "5",
                    "--rods", "4", "--t-end", "1", "--out", cls.one, "--quiet"])
        assert r.returncode == 0, r.stderr

    def setUp(self):
        self.work = cu.tmpdir()
        self.camp = os.path.join(self.work, "camp.h5")
        with open(self.ref, "rb") as a, open(self.camp, "wb") as b:
            b.write(a.read())

    def refused(self, cmd, rc, *needles, cwd=None):
        """Runs `cmd`, checks exit code `rc`, one rodperc line with `needles`, nothing changed."""
        before = snapshot(self.work)
        r = cu.run(cmd, cwd=cwd)
        self.assertEqual(r.returncode, rc, r.stdout + r.stderr)
        self.assert_one_line(r.stderr, *needles)
        self.assertEqual(snapshot(self.work), before, "a file was changed, added or removed")
        return r

    # ---- readers never write onto a store ----

    def test_status_pending_manifest_onto_the_store(self):
        for force in ([], ["--force"]):
            self.refused([cu.BIN, "status", self.camp, "--pending-manifest", self.camp, *force], 2,
                         self.camp, "--pending-manifest")

    def test_status_pending_manifest_onto_an_existing_file(self):
        other = os.path.join(self.work, "notes.json")
        with open(other, "w") as f:
            f.write("{}\n")
        self.refused([cu.BIN, "status", self.camp, "--pending-manifest", other], 2, other, "--force")
        r = cu.run([cu.BIN, "status", self.camp, "--pending-manifest", other, "--force"])
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(other) as f:
            self.assertIn("rodperc_manifest", f.read())

    def test_plan_manifest_onto_a_store_or_the_sweep(self):
        sweep = os.path.join(self.work, "tiny.json")
        with open(cu.sweep_file("tiny.json")) as a, open(sweep, "w") as b:
            b.write(a.read())
        for force in ([], ["--force"]):
            self.refused([cu.BIN, "plan", sweep, "--manifest", self.camp, *force], 2, self.camp,
                         "HDF5")
            self.refused([cu.BIN, "plan", sweep, "--manifest", sweep, *force], 2, sweep, "input")
        # The sweep through a link, or a `..` path: the same file.
        link = os.path.join(self.work, "link.json")
        os.symlink("tiny.json", link)
        sub = os.path.join(self.work, "sub")
        os.mkdir(sub)
        self.refused([cu.BIN, "plan", link, "--manifest", os.path.join(sub, "..", "tiny.json"),
                      "--force"], 2, "input")

    # ---- writers never replace without --force, never a store ----

    def test_pores_out_onto_a_store_or_any_file(self):
        for force in ([], ["--force"]):
            self.refused([cu.BIN, "pores", self.bed_txt, "--out", self.camp, *force], 2, self.camp,
                         "campaign store")
        other = os.path.join(self.work, "other.h5")
        with open(other, "w") as f:
            f.write("mine\n")
        self.refused([cu.BIN, "pores", self.bed_txt, "--out", other], 2, other, "--force")

    def test_run_force_onto_a_campaign_store_of_an_older_format(self):
        with h5py.File(self.camp, "r+") as f:
            f.attrs["format_version"] = 3
        self.refused([cu.BIN, "run", "--bed", self.bed_txt, "--R", "7", "--Lstar", "0.43",
                      "--rods", "2", "--t-end", "1", "--out", self.camp, "--force"], 2, self.camp,
                     "campaign store", "format version 3")

    def test_export_through_a_planted_link_or_over_an_earlier_export(self):
        v = os.path.join(self.work, "v")
        os.mkdir(v)
        os.symlink("../camp.h5", os.path.join(v, "bed.vtp"))
        for force in ([], ["--force"]):
            self.refused([cu.BIN, "export", self.one, "--vtk", v, "--frames", "2", *force], 2,
                         "bed.vtp", "symbolic link")
        here = os.path.join(self.work, "here")
        os.mkdir(here)
        with open(os.path.join(here, "task.pvd"), "w") as f:
            f.write("my own ParaView state\n")
        self.refused([cu.BIN, "export", self.one, "--vtk", ".", "--frames", "2"], 2, "task.pvd",
                     "--force", cwd=here)
        r = cu.run([cu.BIN, "export", self.one, "--vtk", ".", "--frames", "2", "--force"], cwd=here)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len([x for x in os.listdir(here) if x.startswith("rods_")]), 2)
        with open(os.path.join(here, "task.pvd")) as f:
            self.assertIn("Collection", f.read())

    def test_outputs_that_are_links_directories_or_devices(self):
        link = os.path.join(self.work, "m.json")
        os.symlink("camp.h5", link)
        for force in ([], ["--force"]):
            self.refused([cu.BIN, "plan", cu.sweep_file("tiny.json"), "--manifest", link, *force],
                         2, link, "symbolic link")
        self.refused([cu.BIN, "plan", cu.sweep_file("tiny.json"), "--manifest", self.work], 2,
                     "directory")
        self.refused([cu.BIN, "plan", cu.sweep_file("tiny.json"), "--manifest", "/dev/null"], 2,
                     "not a regular file")

    def test_index_csv_and_out(self):
        csv = os.path.join(self.work, "csv")
        r = cu.run([cu.BIN, "index", self.camp, "--csv", csv, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.refused([cu.BIN, "index", self.camp, "--csv", csv, "--quiet"], 2, ".csv", "--force")
        r = cu.run([cu.BIN, "index", self.camp, "--csv", csv, "--quiet", "--force"])
        self.assertEqual(r.returncode, 0, r.stderr)
        for force in ([], ["--force"]):
            self.refused([cu.BIN, "index", self.camp, "--out", self.camp, "--quiet", *force], 2,
                         self.camp)

    # ---- the lock follows the file ----

    def test_lock_file_planted_as_a_link(self):
        os.symlink("camp.h5", self.camp + ".lock")
        self.refused(cu.mpirun_cmd(2, "sweep", "--resume", self.camp, "--quiet"), 2,
                     "lock file", "symbolic link")
        self.refused([cu.BIN, "index", self.camp, "--quiet"], 2, "lock file", "symbolic link")

    def test_writers_through_a_link_or_a_hard_link_meet_the_lock(self):
        s = self.path("s.h5")
        link = os.path.join(self.dir, "l.h5")
        hard = os.path.join(self.dir, "hard.h5")
        for p in (link, hard):
            if os.path.lexists(p):
                os.remove(p)
        # Four writers try while it runs: the longer of the two slow sweeps.
        p = self.start(3, self.slower, s)
        self.assertTrue(self.wait_done(s, p), "no task finished")
        os.symlink("s.h5", link)
        os.link(s, hard)
        r = cu.run([cu.BIN, "pores", hard, "--write"])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "hard link")
        r = cu.run([cu.BIN, "index", link, "--partial", "--quiet"])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by rodperc sweep")
        r = cu.run(cu.mpirun_cmd(3, "sweep", self.slow, "--store", link, "--quiet"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by rodperc sweep")
        r = cu.run(cu.mpirun_cmd(2, "sweep", "--resume", hard, "--quiet"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by", "hard link")
        self.assertIsNone(p.poll(), "the sweep ended before every writer had tried")
        rc, err = self.finish(p)
        self.assertEqual(rc, 0, err)
        self.assert_complete_once(s)
        self.assert_equals_reference_slow(s)
        os.remove(hard)
        os.remove(link)

    def test_pores_write_is_a_store_writer(self):
        s = self.path("pw.h5")
        p = self.start(3, self.slow, s)
        self.assertTrue(self.wait_done(s, p), "no task finished")
        r = cu.run([cu.BIN, "pores", s, "--write"])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by rodperc sweep")
        rc, err = self.finish(p)
        self.assertEqual(rc, 0, err)
        self.assert_equals_reference_slow(s)  # h5dump and h5py open it, every task verifies
        r = cu.run([cu.BIN, "pores", s, "--write"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(subprocess.run(["h5dump", "-H", s], capture_output=True).returncode, 0)
        with h5py.File(s, "r") as f:
            ids = [x.decode() if isinstance(x, bytes) else x for x in f["beds/ids"][()]]
            for b in ids:
                self.assertEqual(f["beds/%s/pores" % b].attrs["complete"], 1)

    def test_pores_write_on_a_nearly_full_disk(self):
        mnt = os.path.join(self.work, "mnt")
        size_kb = os.path.getsize(self.camp) // 1024 + 64
        if not tmpfs(mnt, size_kb):
            self.skipTest("no tmpfs here (needs root)")
        try:
            s = os.path.join(mnt, "camp.h5")
            with open(self.camp, "rb") as a, open(s, "wb") as b:
                b.write(a.read())
            before = cu.file_digest(s)
            r = cu.run([cu.BIN, "pores", s, "--write"])
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assert_one_line(r.stderr, "needs")
            self.assertEqual(cu.file_digest(s), before)
            self.assertEqual(subprocess.run(["h5dump", "-H", s], capture_output=True).returncode, 0)
        finally:
            umount(mnt)

    def test_two_writers_racing_for_one_new_output(self):
        # Without --force, a file that appears while a command writes is not replaced.
        out = os.path.join(self.work, "race.json")
        procs = [subprocess.Popen([cu.BIN, "plan", cu.sweep_file("tiny.json"), "--manifest", out],
                                  env=cu.ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True) for _ in range(4)]
        rcs = [q.wait() for q in procs]
        for q in procs:
            q.stdout.close()
            q.stderr.close()
        self.assertEqual(sorted(rcs), [0, 2, 2, 2], rcs)
        self.assertEqual([x for x in os.listdir(self.work) if ".tmp-" in x], [])


if __name__ == "__main__":
    unittest.main(verbosity=2)
