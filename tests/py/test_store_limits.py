"""Limits: full disks (a clear refusal up front or a clean stop: never failed tasks, a
hang or a segfault), run/bed never replace files silently, the table of bad inputs (exit code
and one line naming the problem; docs/errors.md summarises it), and plan's store size against a
real store. Each case failed on the code before the writer lock and the space checks."""
import json
import os
import shutil
import subprocess
import sys
import time
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402
from safety_base import TINY, StoreSafetyBase, rodperc_lines, tmpfs, umount, write_json  # noqa: E402


class StoreLimits(StoreSafetyBase):
    # ---- 3, 4, 6: full disks ----

    def test_store_larger_than_the_disk_fails_at_creation(self):
        store = self.path("toolarge.h5")
        # Without a mount: the free space the store sees, faked (mpirun itself cannot run under
        # a small ulimit -f: its shared-memory files are larger). The message gives the size.
        env = dict(cu.ENV, RODPERC_TEST_FREE_BYTES="300000")
        rc, err = self.finish(self.start(3, TINY, store, env=env), timeout=60)
        self.assertEqual(rc, 1, err)
        self.assert_one_line(err, "needs", "bytes", "300000 bytes) free")
        self.assertFalse(os.path.exists(store))
        self.assertFalse(os.path.exists(store + ".creating"))
        mnt = os.path.join(self.dir, "small_fs")
        if not tmpfs(mnt, 400):
            return  # no mount here: ulimit covered it
        try:
            store = os.path.join(mnt, "s.h5")
            r = cu.sweep(3, TINY, store, timeout=60)
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assert_one_line(r.stderr, "needs", "free")
            self.assertEqual(sorted(os.listdir(mnt)), ["s.h5.lock"])
        finally:
            umount(mnt)

    def test_write_error_during_a_sweep_stops_it_cleanly(self):
        for n, k in ((3, 9), (1, 9), (3, 30)):
            store = self.path("enospc_%d_%d.h5" % (n, k))
            env = dict(cu.ENV, RODPERC_TEST_FAIL_WRITE=str(k))
            t0 = time.time()
            rc, err = self.finish(self.start(n, TINY, store, env=env), timeout=90)
            self.assertEqual(rc, 1, err)
            self.assertLess(time.time() - t0, 60)
            self.assert_one_line(err, "No space left on device", "resume")
            st = cu.status(store)
            self.assertEqual(st["failed"], 0, "a store failure was recorded as a failed task")
            self.assertEqual(st["done"] + st["pending"] + st["corrupt"], st["total"])
            r = cu.sweep(3, TINY, store)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assert_equals_reference(store)

    def test_run_on_a_full_disk(self):
        mnt = os.path.join(self.dir, "run_fs")
        mounted = tmpfs(mnt, 100)
        if not mounted:
            os.makedirs(mnt, exist_ok=True)
        try:
            out = os.path.join(mnt, "o.h5")
            args = ["run", "--R", "7", "--Lstar", "1", "--rods", "64", "--t-end", "8", "--n-bed", "400", "--out", out,
                    "--quiet"]
            limit = "" if mounted else "ulimit -f 100; "
            r = cu.run(["bash", "-c", limit + "exec " + " ".join([cu.BIN] + args)])
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assert_one_line(r.stderr, "needs")
            self.assertEqual(os.listdir(mnt), [])
            # Past the checks (test hook), the write errors themselves: one line, no segfault.
            env = dict(cu.ENV, RODPERC_TEST_NO_SPACE_CHECK="1")
            r = subprocess.run(["bash", "-c", limit + "exec " + " ".join([cu.BIN] + args)], env=env,
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assert_one_line(r.stderr, "failed")
            self.assertEqual(os.listdir(mnt), [])
        finally:
            if mounted:
                umount(mnt)

    def test_index_on_a_full_disk_leaves_the_store_as_it_was(self):
        store = self.path("index_full.h5")
        shutil.copy(self.ref, store)
        before = cu.file_digest(store)
        blocks = os.path.getsize(store) // 1024 + 4
        r = cu.run(["bash", "-c", "ulimit -f %d; exec %s index %s --quiet" % (blocks, cu.BIN, store)])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "index", "needs")
        self.assertEqual(cu.file_digest(store), before)
        # The unwritable --csv folder is found before anything is written.
        blocker = os.path.join(self.dir, "a_file")
        open(blocker, "w").close()
        r = cu.run([cu.BIN, "index", store, "--csv", os.path.join(blocker, "csv"), "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assert_one_line(r.stderr, "--csv")
        self.assertEqual(cu.file_digest(store), before)
        # With room, it works; a leftover /index.tmp (an interrupted index) is recovered.
        with h5py.File(store, "a") as f:
            f.create_group("index.tmp")
        r = cu.run([cu.BIN, "index", store, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        with h5py.File(store, "r") as f:
            self.assertIn("index", f)
            self.assertNotIn("index.tmp", f)
        self.assertEqual(subprocess.run(["h5dump", "-H", store], capture_output=True).returncode, 0)

    # ---- 5: never replace silently ----

    def test_run_and_bed_refuse_to_overwrite(self):
        run = [cu.BIN, "run", "--R", "7", "--Lstar", "1", "--rods", "4", "--t-end", "1", "--n-bed", "400", "--quiet"]
        out = self.path("single.h5")
        self.assertEqual(cu.run(run + ["--out", out]).returncode, 0)
        before = cu.file_digest(out)
        r = cu.run(run + ["--seed", "2", "--out", out])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assert_one_line(r.stderr, "exists", "--force")
        self.assertEqual(cu.file_digest(out), before)
        r = cu.run(run + ["--seed", "2", "--out", out, "--force"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotEqual(cu.file_digest(out), before)
        campaign = self.path("campaign_copy.h5")
        shutil.copy(self.ref, campaign)
        before = cu.file_digest(campaign)
        for cmd in (run + ["--out", campaign, "--force"],
                    [cu.BIN, "bed", "--seed", "1", "--n-bed", "50", "--out", campaign, "--force", "--quiet"]):
            r = cu.run(cmd)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assert_one_line(r.stderr, "campaign store", "never")
            self.assertEqual(cu.file_digest(campaign), before)
        bed = self.path("bed.h5")
        bed_cmd = [cu.BIN, "bed", "--seed", "1", "--n-bed", "50", "--out", bed, "--quiet"]
        self.assertEqual(cu.run(bed_cmd).returncode, 0)
        r = cu.run(bed_cmd)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assert_one_line(r.stderr, "exists", "--force")
        self.assertEqual(cu.run(bed_cmd + ["--force"]).returncode, 0)

    # ---- 8, 10: bad inputs ----

    def test_bad_input_table(self):
        d = self.dir
        texts = {
            "huge_sphere.txt": "box 10 10 10\n1 1 -1 1e9\n",
            "huge_box.txt": "box 1e9 10 10\n1 1 -1 1\n",
            "small_box.txt": "box 0.5 10 10\n0.1 1 -0.1 1\n",
            "coincident.txt": "box 10 10 10\n1 1 -1 1\n2 2 -2\n1 1 -1 1\n",
        }
        for name, text in texts.items():
            with open(os.path.join(d, name), "w") as f:
                f.write(text)
        overflow = os.path.join(d, "overflow.json")
        with open(overflow, "w") as f:
            f.write(json.dumps(self.tiny).replace('"t_end_T": 8', '"t_end_T": 1e400'))
        huge = json.loads(json.dumps(self.tiny))
        huge.pop("tasks")
        huge["grid"] = {"R": [7], "Lstar": [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4], "n": "auto",
                        "seeds": {"count": 10, "first": 1}}
        huge["run"] = {"n_rods": 2000000, "t_end_T": 10000, "sample_dt_T": 1}
        huge_sweep = write_json(os.path.join(d, "huge.json"), huge)  # a 240 TB store
        foreign = os.path.join(d, "foreign_format.h5")
        with h5py.File(foreign, "w") as f:
            f.attrs["format"] = 3
            f["x"] = [1, 2, 3]
        os.makedirs(os.path.join(d, "a_dir"), exist_ok=True)
        run_t = [cu.BIN, "run", "--R", "7", "--Lstar", "1", "--rods", "8", "--quiet", "--out"]
        run = run_t[:-2] + ["--t-end", "2", "--quiet", "--out"]
        o = os.path.join(d, "bad_out.h5")
        missing = os.path.join(d, "missing.h5")
        # (command, expected exit code, message fragments): docs/errors.md summarises this table.
        table = [
            (run + [o, "--gamma-n", "-1", "--n-bed", "400"], 2, ["--gamma-n", "gamma_n_g_s >= 0"]),
            (run + [o, "--bed", os.path.join(d, "huge_sphere.txt")], 2, ["huge_sphere.txt:2", "diameter", "at most"]),
            (run + [o, "--bed", os.path.join(d, "huge_box.txt")], 2, ["box side Lx", "at most 1000"]),
            (run + [o, "--bed", os.path.join(d, "small_box.txt")], 2, ["does not fit the box"]),
            (run + [o, "--bed", os.path.join(d, "coincident.txt")], 2, ["spheres 1 and 3", "same centre"]),
            ([cu.BIN, "run", "--R", "7", "--Lstar", "1", "--rods", "1e8", "--t-end", "8", "--out", o], 2,
             ["--rods 100000000", "memory", "lower --rods"]),
            (["bash", "-c", "ulimit -v 4000000; exec %s run --R 7 --Lstar 1 --rods 1e5 --t-end 200 --out %s" % (cu.BIN, o)],
             2, ["--rods 100000 with --t-end 200", "memory", "ulimit -v"]),
            (run_t + [o, "--t-end", "1e30", "--n-bed", "400"], 2, ["t_end", "1e7"]),
            (run_t + [o, "--t-end", "1e7", "--n-bed", "400"], 2, ["trajectory samples per rod", "at most"]),
            ([cu.BIN, "plan", huge_sweep, "--rate", "1"], 1, ["needs", "TB", "free"]),
            (cu.mpirun_cmd(2, "sweep", huge_sweep, "--store", os.path.join(d, "huge.h5"), "--quiet"), 1,
             ["needs", "TB", "free"]),
            ([cu.BIN, "plan", overflow, "--rate", "1"], 2, ["overflow.json", "/run/t_end_T", "1e400"]),
            (cu.mpirun_cmd(2, "sweep", overflow, "--store", os.path.join(d, "o1.h5"), "--quiet"), 2,
             ["overflow.json", "/run/t_end_T"]),
            ([cu.BIN, "status", foreign], 2, ["not a rodperc store"]),
            ([cu.BIN, "summary", foreign], 2, ["not a rodperc store"]),
            ([cu.BIN, "index", foreign, "--quiet"], 2, ["not a rodperc store"]),
            (cu.mpirun_cmd(2, "sweep", TINY, "--store", foreign, "--quiet"), 2, ["not a rodperc store"]),
            ([cu.BIN, "status", missing], 2, ["does not exist"]),
            ([cu.BIN, "summary", missing], 2, ["does not exist"]),
            ([cu.BIN, "index", missing], 2, ["does not exist"]),
            (cu.mpirun_cmd(2, "sweep", "--resume", missing, "--quiet"), 2, ["does not exist"]),
            (run + [o, "--bed", missing], 2, ["does not exist"]),
            ([cu.BIN, "plan", "."], 2, ["is a directory"]),
            (cu.mpirun_cmd(2, "sweep", TINY, "--store", os.path.join(d, "a_dir"), "--quiet"), 2, ["is a directory"]),
        ]
        foreign_digest = cu.file_digest(foreign)
        for cmd, code, needles in table:
            t0 = time.time()
            r = cu.run(cmd, timeout=60)
            what = " ".join(cmd[-8:])
            self.assertEqual(r.returncode, code, what + ": " + r.stderr)
            lines = rodperc_lines(r.stderr)
            self.assertEqual(len(lines), 1, what + ": " + r.stderr)
            for n in needles:
                self.assertIn(n, lines[0], what)
            self.assertNotIn("MPI_ABORT", r.stderr, what)
            self.assertLess(time.time() - t0, 30, what + ": refused too slowly")
            self.assertFalse(os.path.exists(o), what)
        self.assertEqual(cu.file_digest(foreign), foreign_digest)
        self.assertFalse(os.path.exists(os.path.join(d, "huge.h5")))

    # ---- 9: plan's numbers ----

    def test_plan_store_size_matches_a_real_store(self):
        r = cu.run([cu.BIN, "plan", TINY, "--json", "--rate", "1", "--store", self.dir])
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout)
        real = os.path.getsize(self.ref)
        self.assertGreaterEqual(j["store_bytes"], real)
        self.assertLess(j["store_bytes"], 1.05 * real)
        # The store's blocks were reserved at creation, not left sparse.
        self.assertGreaterEqual(os.stat(self.ref).st_blocks * 512, real)
        self.assertGreater(j["free_bytes_at_store"], 0)
        self.assertGreater(j["worker_peak_memory_bytes"], 0)
        r = cu.run([cu.BIN, "plan", TINY, "--rate", "1"])
        self.assertIn("store:", r.stdout)
        self.assertIn("memory:", r.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
