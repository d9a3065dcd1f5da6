"""Writers: one writer at a time (a second sweep, a resume or an index during a sweep is
refused with one line naming the holder; a killed writer leaves no lock), and the documented
stop signals. Each case failed on the code before the writer lock and the space checks."""
import os
import signal
import sys
import time
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402
from safety_base import StoreSafetyBase, kill_session, rank_pids  # noqa: E402


class StoreWriters(StoreSafetyBase):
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
        p = self.start(3, self.slower, store)
        self.assertTrue(self.wait_done(store, p), "no task finished")
        before = cu.file_digest(store) if p.poll() is not None else None
        r = cu.run([cu.BIN, "index", store, "--partial", "--quiet"])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by rodperc sweep", "--out")
        r = cu.run(cu.mpirun_cmd(2, "sweep", "--resume", store, "--quiet"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assert_one_line(r.stderr, "is being written by")
        self.assertIsNone(p.poll(), "the sweep ended before both writers had tried")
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

    def test_lock_left_by_a_killed_sweep_is_free(self):
        store = self.path("stale.h5")
        p = self.start(3, self.slow, store)
        self.assertTrue(self.wait_done(store, p))
        kill_session(p)
        self.assertTrue(os.path.exists(store + ".lock"))
        r = cu.run(cu.mpirun_cmd(3, "sweep", "--resume", store, "--quiet"))
        self.assertEqual(r.returncode, 0, r.stderr)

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


if __name__ == "__main__":
    unittest.main(verbosity=2)
