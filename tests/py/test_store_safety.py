"""Issue 9: a store that no command can break. One writer at a time (a second sweep, a resume
or an index during a sweep is refused with one line naming the holder), a full disk is a clear
refusal up front or a clean stop (never failed tasks, a hang or a segfault), run/bed never
replace files silently, the documented stop signals, and every bad input of the table below
refused with the documented exit code and one line that names the problem.

Each case here failed on the code before issue 9 (see the issue's before/after table)."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402

TINY = cu.sweep_file("tiny.json")


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f)
    return path


def rodperc_lines(stderr):
    return [l for l in stderr.splitlines() if l.startswith("rodperc:")]


def session_pids(sid):
    """Live processes of session `sid` (zombies waiting for a reaper excluded)."""
    out = subprocess.run(["ps", "-o", "pid=,stat=", "-s", str(sid)], capture_output=True, text=True).stdout
    return [int(f[0]) for f in (l.split() for l in out.splitlines()) if len(f) == 2 and not f[1].startswith("Z")]


def rank_pids(proc):
    out = subprocess.run(["pgrep", "-s", str(proc.pid), "-x", "rodperc"], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def kill_session(proc, sig=signal.SIGKILL):
    """Every process of the job: mpirun is started as a session leader (start_new_session) and
    Open MPI 4.1 gives each rank its own process group inside that session."""
    for pid in session_pids(proc.pid):
        try:
            os.kill(pid, sig)
        except ProcessLookupError:
            pass
    proc.communicate()


def tmpfs(path, size_kb):
    """A small tmpfs at `path` where the machine allows it (root in CI): True when mounted."""
    os.makedirs(path, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%dk" % size_kb, "tmpfs", path],
                       capture_output=True, text=True)
    return r.returncode == 0


def umount(path):
    subprocess.run(["umount", path], capture_output=True)


class StoreSafety(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        with open(TINY) as f:
            cls.tiny = json.load(f)
        cls.ref = os.path.join(cls.dir, "reference.h5")
        r = cu.sweep(3, TINY, cls.ref)
        assert r.returncode == 0, r.stderr
        cls.ref_data = cu.datasets(cls.ref)
        # A slower variant (same tasks, longer runs) that is still running when a second
        # command comes: about 5 s at -n 3 on 2 cores.
        slow = json.loads(json.dumps(cls.tiny))
        slow["run"] = {"n_rods": 96, "t_end_T": 16}
        cls.slow = write_json(os.path.join(cls.dir, "slow.json"), slow)

    def path(self, name):
        p = os.path.join(self.dir, name)
        for q in (p, p + ".lock"):
            if os.path.isdir(q):
                shutil.rmtree(q)
            elif os.path.exists(q):
                os.remove(q)
        return p

    def start(self, n, sweep, store, *extra, env=None):
        return subprocess.Popen(cu.mpirun_cmd(n, "sweep", sweep, "--store", store, "--quiet", *extra),
                                env=env or cu.ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)

    def finish(self, proc, timeout=180):
        try:
            out, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            kill_session(proc)
            self.fail("the sweep hung (killed after %d s)" % timeout)
        return proc.returncode, err

    def wait_done(self, store, proc, at_least=1, timeout=120):
        t0 = time.time()
        while time.time() - t0 < timeout and proc.poll() is None:
            if os.path.exists(store):
                r = cu.run([cu.BIN, "status", store, "--json"])
                if r.returncode == 0 and json.loads(r.stdout)["done"] >= at_least:
                    return True
            time.sleep(0.2)
        return False

    def assert_one_line(self, stderr, *needles):
        lines = rodperc_lines(stderr)
        self.assertEqual(len(lines), 1, stderr)
        for n in needles:
            self.assertIn(n, lines[0])
        self.assertNotIn("MPI_ABORT", stderr)

    def assert_complete_once(self, store):
        st = cu.status(store)
        self.assertEqual(st["done"], st["total"], st)
        self.assertEqual([t["attempts"] for t in st["tasks"]], [1] * st["total"], "a task was computed twice")

    def assert_equals_reference(self, store):
        data = cu.datasets(store)
        for name, value in self.ref_data.items():
            self.assertEqual(data[name], value, name + " differs from the uninterrupted run")

    # ---- 1, 2: one writer ----

    def test_two_sweeps_on_one_store(self):
        for delay in (0.0, 0.5):
            store = self.path("twice_%g.h5" % delay)
            a = self.start(3, self.slow, store)
            time.sleep(delay)
            b = self.start(3, self.slow, store)
            (ra, ea), (rb, eb) = self.finish(a), self.finish(b)
            self.assertEqual(sorted([ra, rb]), [0, 1], ea + eb)
            loser = eb if rb == 1 else ea
            self.assert_one_line(loser, store, "is being written by rodperc sweep", "pid")
            self.assert_complete_once(store)

    def test_index_and_resume_while_a_sweep_writes(self):
        store = self.path("busy.h5")
        out = self.path("busy_index.h5")
        p = self.start(3, self.slow, store)
        self.assertTrue(self.wait_done(store, p), "no task finished")
        before = cu.file_digest(store) if p.poll() is not None else None
        r = cu.run([cu.BIN, "index", store, "--partial", "--quiet"])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by rodperc sweep", "--out")
        r = cu.run(cu.mpirun_cmd(2, "sweep", "--resume", store, "--quiet"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by")
        # Readers stay allowed, and a partial index into its own file leaves the store alone.
        self.assertEqual(cu.run([cu.BIN, "status", store]).returncode, 0)
        r = cu.run([cu.BIN, "index", store, "--partial", "--out", out, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        with h5py.File(out, "r") as f:
            self.assertIn("index", f)
            self.assertEqual(f.attrs["format"].decode() if isinstance(f.attrs["format"], bytes) else f.attrs["format"],
                             "rodperc-index-file")
        rc, err = self.finish(p)
        self.assertEqual(rc, 0, err)
        if before is not None:
            self.assertEqual(cu.file_digest(store), before)
        self.assert_complete_once(store)
        self.assert_equals_reference_slow(store)
        r = cu.run([cu.BIN, "index", store, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)

    def assert_equals_reference_slow(self, store):
        # h5py and h5dump open it, every task verifies.
        with h5py.File(store, "r") as f:
            self.assertIn("tasks", f)
        self.assertEqual(subprocess.run(["h5dump", "-H", store], capture_output=True).returncode, 0)
        st = cu.status(store)
        self.assertEqual(st["corrupt"], 0)

    def test_lock_left_by_a_killed_sweep_is_free(self):
        store = self.path("stale.h5")
        p = self.start(3, self.slow, store)
        self.assertTrue(self.wait_done(store, p))
        kill_session(p)
        self.assertTrue(os.path.exists(store + ".lock"))
        r = cu.run(cu.mpirun_cmd(3, "sweep", "--resume", store, "--quiet"))
        self.assertEqual(r.returncode, 0, r.stderr)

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

    # ---- 7: the documented stop signals (README, sweep --help, jobs/) ----

    def stop_with(self, name, send):
        store = self.path("signal_%s.h5" % name)
        p = self.start(3, self.slow, store)
        self.assertTrue(self.wait_done(store, p))
        send(p)
        t0 = time.time()
        rc, err = self.finish(p, timeout=120)
        return store, rc, err, time.time() - t0

    def test_clean_stops(self):
        cases = {
            "usr1_to_mpirun": lambda p: os.kill(p.pid, signal.SIGUSR1),
            "usr2_to_mpirun": lambda p: os.kill(p.pid, signal.SIGUSR2),
            "term_to_every_rank": lambda p: [os.kill(q, signal.SIGTERM) for q in rank_pids(p)],
        }
        for name, send in cases.items():
            store, rc, err, dt = self.stop_with(name, send)
            self.assertIn(rc, (0, 3), name + ": " + err)  # 0 when the last tasks were running
            st = cu.status(store)
            self.assertEqual(st["failed"] + st["corrupt"], 0, name)
            self.assertLess(dt, 60, name)
            r = cu.sweep(3, self.slow, store)
            self.assertEqual(r.returncode, 0, name + ": " + r.stderr)
            self.assert_complete_once(store)

    def test_sigterm_to_mpirun_is_a_kill_that_loses_nothing_finished(self):
        # Documented: Open MPI 4.1 cannot forward SIGTERM (ess_base_forward_signals refuses it);
        # it kills the ranks. Finished tasks stay, the ones in flight rerun on resume.
        store, rc, err, dt = self.stop_with("term_to_mpirun", lambda p: os.kill(p.pid, signal.SIGTERM))
        self.assertNotEqual(rc, 0)
        st = cu.status(store)
        self.assertGreaterEqual(st["done"], 1)
        self.assertEqual(st["failed"], 0)
        r = cu.sweep(3, self.slow, store)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(cu.status(store)["done"], st["total"])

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
            (run + [o, "--gamma-n", "-1", "--n-bed", "400"], 2, ["gamma_n", "0 <= gamma_n"]),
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
