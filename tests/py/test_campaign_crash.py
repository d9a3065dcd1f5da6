"""Crash consistency: SIGKILL the whole mpirun at random moments of a small sweep, and a single
worker rank; after each kill the store opens with h5dump and h5py and `rodperc status` is
consistent; after the final resume the results equal those of an uninterrupted run, every task
done exactly once."""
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


def start(store, n=3):
    return subprocess.Popen(cu.mpirun_cmd(n, "sweep", SWEEP, "--store", store, "--quiet"),
                            env=cu.ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def wait_for_file(path, proc, timeout=120):
    t0 = time.time()
    while not os.path.exists(path):
        if proc.poll() is not None or time.time() - t0 > timeout:
            return False
        time.sleep(0.02)
    return True


def kill_group(proc):
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()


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
            p = start(store)
            if not wait_for_file(store, p):
                kill_group(p)
                continue
            # A random moment of the run (the store exists: the kill hits the end of creation,
            # bed building, tasks in flight or the final close).
            time.sleep(rng.uniform(0.0, 0.4 * self.duration))
            finished = p.poll() is not None
            kill_group(p)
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


if __name__ == "__main__":
    unittest.main(verbosity=2)
