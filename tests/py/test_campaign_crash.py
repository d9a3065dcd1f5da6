"""Crash consistency: SIGKILL every process of the job at random moments of a small sweep, just
before a rank's k-th store write (RODPERC_TEST_ABORT_BEFORE_WRITE), and a single worker rank;
after each kill the store opens with h5dump and h5py and `rodperc status` is consistent; after
the final resume the results equal those of an uninterrupted run, every task done exactly once.

Open MPI 4.1's mpirun puts each rank in a process group of its own, so killing mpirun's group
leaves the ranks writing for a while: the job is started as a session (start_new_session) and
every process of the session is killed."""
import json
import os
import random
import signal
import subprocess
import sys
import time
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402

SWEEP = cu.sweep_file("tiny.json")


def start(store, n=3, sweep=SWEEP):
    return subprocess.Popen(cu.mpirun_cmd(n, "sweep", sweep, "--store", store, "--quiet"),
                            env=cu.ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def wait_for_file(path, proc, timeout=120):
    t0 = time.time()
    while not os.path.exists(path):
        if proc.poll() is not None or time.time() - t0 > timeout:
            return False
        time.sleep(0.02)
    return True


def session_pids(sid):
    """Live processes of session `sid` (zombies waiting for a reaper excluded)."""
    out = subprocess.run(["ps", "-o", "pid=,stat=", "-s", str(sid)], capture_output=True, text=True).stdout
    return [int(f[0]) for f in (l.split() for l in out.splitlines()) if len(f) == 2 and not f[1].startswith("Z")]


def kill_group(proc):
    """SIGKILL every process of the job's session (mpirun, its daemons, every rank)."""
    for _ in range(3):
        pids = session_pids(proc.pid)
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if not pids:
            break
        time.sleep(0.05)
    proc.wait()
    assert not session_pids(proc.pid), "a process of the job survived the kill"


def run_and_kill(store, rng, duration, lo=0.0, hi=0.8, sweep=SWEEP):
    """Starts the sweep, kills the whole job at a random moment between lo and hi of a run's
    duration once the store exists. None when the store never appeared; else whether the run
    had finished before the kill."""
    p = start(store, sweep=sweep)
    if not wait_for_file(store, p):
        kill_group(p)
        return None
    time.sleep(rng.uniform(lo * duration, hi * duration))
    finished = p.poll() is not None
    kill_group(p)
    return finished


class CrashConsistency(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.ref = os.path.join(cls.dir, "reference.h5")
        t0 = time.time()
        r = cu.sweep(3, SWEEP, cls.ref)
        assert r.returncode == 0, r.stderr
        cls.duration = time.time() - t0
        cls.ref_data = cu.datasets(cls.ref)

    def check_consistent(self, store, previous_done):
        # Opens with h5dump (headers) and h5py, and status verifies every task.
        r = subprocess.run(["h5dump", "-H", store], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        with h5py.File(store, "r") as f:
            self.assertEqual(f.attrs["format"].decode() if isinstance(f.attrs["format"], bytes) else f.attrs["format"],
                             "rodperc-store")
            self.assertIn("tasks", f)
        st = cu.status(store)
        self.assertEqual(st["done"] + st["pending"] + st["failed"] + st["corrupt"], st["total"])
        self.assertEqual(st["failed"], 0)
        self.assertGreaterEqual(st["done"], previous_done, "a finished task was lost")
        return st

    def finish_and_compare(self, store):
        r = cu.sweep(3, SWEEP, store)
        self.assertEqual(r.returncode, 0, r.stderr)
        st = cu.status(store)
        self.assertEqual(st["done"], st["total"])
        self.assertEqual(st["corrupt"], 0)
        data = cu.datasets(store)
        for name, value in self.ref_data.items():
            self.assertEqual(data[name], value, name + " differs from the uninterrupted run")
        return st

    def test_kill_whole_job_at_random_moments(self):
        rng = random.Random(20261213)
        store = os.path.join(self.dir, "killed.h5")
        done = 0
        kills = 0
        tries = 0
        while kills < 6 and tries < 40:
            tries += 1
            # A random moment of the run (the store exists: the kill hits the end of creation,
            # bed building, tasks in flight or the final close).
            # (Up to 0.8 of a run: now that the ranks really die with mpirun, earlier kills all
            # land in the bed builds.)
            finished = run_and_kill(store, rng, self.duration)
            if finished is None:
                continue
            st = self.check_consistent(store, done)
            print("kill %d: done %d pending %d corrupt %d attempts %s" % (
                tries, st["done"], st["pending"], st["corrupt"],
                [t["attempts"] for t in st["tasks"]]), file=sys.stderr)
            done = st["done"]
            if not finished:
                kills += 1
            if done == st["total"]:
                # Finished between kills: it must equal the uninterrupted run; start a new
                # store so that the remaining kills also land mid-run.
                self.finish_and_compare(store)
                os.remove(store)
                done = 0
        self.assertGreaterEqual(kills, 5, "too few kills landed mid-run")
        st = self.finish_and_compare(store)
        # No duplicates: every task appears once, done; attempts count the interrupted tries.
        ids = [t["id"] for t in st["tasks"]]
        self.assertEqual(len(ids), len(set(ids)))

    def test_kill_just_before_the_kth_store_write(self):
        # Every rank counts its own hyperslab writes (a task's slices, its completion record,
        # attempts, beds); the first rank to reach write k dies, mpirun takes the job down, and
        # whatever is left of the job is killed too.
        store = os.path.join(self.dir, "write_killed.h5")
        done = 0
        # k = 1: the first write of creation; small k: between the slices of a first task; large
        # k: around the completion record of a later task (about 75 writes per task).
        for n, k in ((3, 1), (3, 4), (2, 40), (4, 76), (3, 150), (2, 230)):
            env = dict(cu.ENV, RODPERC_TEST_ABORT_BEFORE_WRITE=str(k))
            p = subprocess.Popen(cu.mpirun_cmd(n, "sweep", SWEEP, "--store", store, "--quiet"), env=env,
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
            try:
                p.wait(timeout=120)
            except subprocess.TimeoutExpired:
                pass
            kill_group(p)
            if not os.path.exists(store):
                # Killed while the store was being created: only the temporary file is left.
                self.assertEqual(done, 0)
                continue
            st = self.check_consistent(store, done)
            print("write kill n=%d k=%d: done %d pending %d corrupt %d" % (n, k, st["done"], st["pending"],
                                                                        st["corrupt"]), file=sys.stderr)
            done = st["done"]
        self.finish_and_compare(store)

    def test_kill_one_worker_rank(self):
        store = os.path.join(self.dir, "worker_killed.h5")
        p = start(store)
        self.assertTrue(wait_for_file(store, p))
        time.sleep(0.3 * self.duration)
        # The rodperc processes of the job: the master is the lowest pid; kill the newest.
        out = subprocess.run(["pgrep", "-s", str(os.getpgid(p.pid)), "-x", "rodperc"],
                             capture_output=True, text=True).stdout.split()
        pids = sorted(int(x) for x in out)
        if len(pids) >= 2:
            os.kill(pids[-1], signal.SIGKILL)
        try:
            p.wait(timeout=120)  # mpirun takes the rest of the job down
        except subprocess.TimeoutExpired:
            kill_group(p)
        kill_group(p)
        self.check_consistent(store, 0)
        self.finish_and_compare(store)


class BlocksCrashConsistency(unittest.TestCase):
    """The same kills on a sweep whose tasks run in blocks of rods (run.rods_per_block): a kill
    loses no stored block (the rods stored never decrease), and the final store equals the
    unsplit clean run (every dataset but the run-time ones and the sweep text, which names
    rods_per_block)."""

    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        with open(SWEEP) as fh:
            s = json.load(fh)
        s["run"]["rods_per_block"] = 8
        cls.sweep = os.path.join(cls.dir, "tiny_blocks.json")
        with open(cls.sweep, "w") as fh:
            json.dump(s, fh)
        cls.ref = os.path.join(cls.dir, "unsplit.h5")
        r = cu.sweep(3, SWEEP, cls.ref)
        assert r.returncode == 0, r.stderr
        t0 = time.time()
        r = cu.sweep(3, cls.sweep, os.path.join(cls.dir, "clean_blocks.h5"))
        assert r.returncode == 0, r.stderr
        cls.duration = time.time() - t0
        cls.ref_data = {k: v for k, v in cu.datasets(cls.ref).items() if k != "/meta/sweep"}

    def rods_stored(self, store):
        st = cu.status(store)
        self.assertEqual(st["done"] + st["pending"] + st["failed"] + st["corrupt"], st["total"])
        self.assertEqual(st["failed"], 0)
        return st, sum(t["rods_stored"] for t in st["tasks"])

    def test_kill_split_sweep_at_random_moments(self):
        rng = random.Random(20261215)
        store = os.path.join(self.dir, "killed_blocks.h5")
        stored = 0
        kills = tries = 0
        while kills < 5 and tries < 30:
            tries += 1
            finished = run_and_kill(store, rng, self.duration, 0.1, 1.0, self.sweep)
            if finished is None:
                continue
            st, now = self.rods_stored(store)
            print("blocks kill %d: done %d partial %d rods stored %d" % (tries, st["done"], st["partial"], now),
                  file=sys.stderr)
            self.assertGreaterEqual(now, stored, "a stored block was lost")
            stored = now
            if not finished:
                kills += 1
            if st["done"] == st["total"]:
                os.remove(store)
                stored = 0
        self.assertGreaterEqual(kills, 4, "too few kills landed mid-run")
        r = cu.sweep(3, self.sweep, store)
        self.assertEqual(r.returncode, 0, r.stderr)
        st, now = self.rods_stored(store)
        self.assertEqual((st["done"], st["partial"]), (st["total"], 0))
        self.assertEqual(now, sum(t["rods"] for t in st["tasks"]))  # every rod stored, once
        data = {k: v for k, v in cu.datasets(store).items() if k != "/meta/sweep"}
        self.assertEqual(sorted(data), sorted(self.ref_data))
        for name, value in self.ref_data.items():
            self.assertEqual(data[name], value, name + " differs from the unsplit clean run")


if __name__ == "__main__":
    unittest.main(verbosity=2)
