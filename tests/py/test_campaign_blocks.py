"""Tasks in blocks of rods (docs/store_layout.md, "Tasks in blocks"): a task run in blocks, on
more workers than tasks, interrupted and resumed with other blocks, stores exactly the bytes of
the unsplit task. Compared: every dataset of the store but the run-time ones (wall_s, rank,
attempts: campaign_util.RUNTIME) and, between sweeps that differ only in run.rods_per_block,
/meta/sweep (the recorded sweep text, which names it)."""
import json
import os
import re
import subprocess
import sys
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402

TINY = cu.sweep_file("tiny.json")


def with_blocks(src, dst, rods_per_block, **run):
    with open(src) as fh:
        s = json.load(fh)
    s["run"].update(run)
    if rods_per_block is not None:
        s["run"]["rods_per_block"] = rods_per_block
    with open(dst, "w") as fh:
        json.dump(s, fh)
    return dst


def four_tasks(dst):
    """4 tasks of 32 rods (2 L* x 2 seeds), 4 T: for the run on more workers than tasks."""
    s = {"rodperc_sweep": 1, "name": "four", "bed": {"n_bed": 400},
         "run": {"n_rods": 32, "t_end_T": 4, "trace_rods": 2},
         "grid": {"R": [7], "Lstar": [0.43, 1.0], "n": "auto", "seeds": {"count": 2, "first": 1}}}
    with open(dst, "w") as fh:
        json.dump(s, fh)
    return dst


def without_meta(data):
    return {k: v for k, v in data.items() if k != "/meta/sweep"}


class Blocks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.ref = os.path.join(cls.dir, "unsplit.h5")
        r = cu.sweep(2, TINY, cls.ref)  # one worker: every task whole
        assert r.returncode == 0, r.stderr
        cls.ref_data = cu.datasets(cls.ref)

    def assert_same(self, store, data=None, meta=False):
        want = self.ref_data if data is None else data
        got = cu.datasets(store)
        if not meta:
            want, got = without_meta(want), without_meta(got)
        self.assertEqual(sorted(got), sorted(want))
        for name in want:
            self.assertEqual(got[name], want[name], name + " differs from the unsplit run")

    def split_run_equals_unsplit(self, ranks, rods_per_block, units):
        sweep = with_blocks(TINY, os.path.join(self.dir, "blocks%d.json" % rods_per_block), rods_per_block)
        store = os.path.join(self.dir, "blocks%d.h5" % rods_per_block)
        r = cu.run(cu.mpirun_cmd(ranks, "sweep", sweep, "--store", store))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stderr, r"6 tasks in blocks of rods \(%d units" % units)
        self.assert_same(store)
        st = cu.status(store)
        self.assertEqual((st["done"], st["partial"]), (6, 0))
        # Provenance (not compared above): the combine records the lanes its blocks ran with.
        with h5py.File(store, "r") as f:
            lanes = f["tasks/dem_lanes"][()]
        self.assertTrue((lanes >= 2).all(), lanes)

    def test_split_task_equals_unsplit_byte_for_byte(self):
        # Blocks of 2 rods: the traced rods 0..2 and the contact slots straddle blocks.
        self.split_run_equals_unsplit(3, 2, 192)
        # One rank (no master: the same units in order, POSIX driver) and other blocks.
        self.split_run_equals_unsplit(1, 9, 48)

    def test_more_workers_than_tasks_splits_automatically_and_every_worker_works(self):
        sweep = four_tasks(os.path.join(self.dir, "four.json"))
        ref = os.path.join(self.dir, "four_ref.h5")
        r = cu.sweep(2, sweep, ref)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(cu.status(ref)["done"], 4)
        store = os.path.join(self.dir, "four_n9.h5")
        r = cu.run(cu.mpirun_cmd(9, "sweep", sweep, "--store", store))
        self.assertEqual(r.returncode, 0, r.stderr)
        line = [ln for ln in r.stderr.splitlines() if "workers busy" in ln]
        print(line, file=sys.stderr)
        m = re.search(r"units (\d+) whole, (\d+) blocks, (\d+) combines; workers busy (\d+) of (\d+) "
                      r"\(units per worker (\d+) to (\d+)\)", r.stderr)
        self.assertIsNotNone(m, r.stderr)
        whole, blocks, combines, busy, workers, lo, hi = map(int, m.groups())
        # ceil(3 * 8 / 4) = 6 blocks per task of max(4, ceil(32 / 6)) = 6 rods.
        self.assertEqual((whole, blocks, combines), (0, 24, 4))
        self.assertEqual((busy, workers), (8, 8))
        self.assertGreaterEqual(lo, 1)
        # The automatic split changes the dispatch, not one stored byte (the sweep text too).
        self.assert_same(store, cu.datasets(ref), meta=True)

    def killed_split_run(self, name):
        """A sweep in blocks of 5 rods that dies before a rank's 700th store write: some blocks
        are stored, no task combined. Returns the store and the rods it holds."""
        sweep = with_blocks(TINY, os.path.join(self.dir, name + ".json"), 5)
        store = os.path.join(self.dir, name + ".h5")
        env = dict(cu.ENV, RODPERC_TEST_ABORT_BEFORE_WRITE="700")
        p = subprocess.run(cu.mpirun_cmd(2, "sweep", sweep, "--store", store, "--quiet"), env=env,
                           capture_output=True, text=True, timeout=300)
        self.assertNotEqual(p.returncode, 0)
        st = cu.status(store)
        stored = sum(t["rods_stored"] for t in st["tasks"] if t["state"] != "done")
        self.assertGreater(stored, 0)
        return store, stored

    def test_pending_manifest_resumes_per_block(self):
        store, stored = self.killed_split_run("manifest5")
        manifest = os.path.join(self.dir, "pending.json")
        r = cu.run([cu.BIN, "status", store, "--pending-manifest", manifest])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = cu.run(cu.mpirun_cmd(3, "sweep", "--manifest", manifest, "--store", store))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("%d rods stored before)" % stored, r.stderr)
        st = cu.status(store)
        self.assertEqual((st["done"], st["partial"]), (6, 0))
        self.assert_same(store)

    def test_resume_keeps_stored_blocks_and_status_counts_them(self):
        store, _ = self.killed_split_run("blocks5")
        st = cu.status(store)
        self.assertLess(st["done"], 6)
        self.assertGreaterEqual(st["partial"], 1, "no block was kept")
        stored = sum(t["rods_stored"] for t in st["tasks"] if t["state"] != "done")
        self.assertEqual(stored, st["partial_rods_stored"])
        self.assertGreater(stored, 0)
        r = cu.run([cu.BIN, "status", store])
        self.assertIn("rods stored (blocks; resume keeps them)", r.stdout)
        # Resume with other blocks (automatic: one worker, no split): the stored rods are kept
        # (only the missing ones run, then the combine) and the result is the unsplit one.
        r = cu.run(cu.mpirun_cmd(2, "sweep", TINY, "--store", store))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stderr, r"tasks in blocks of rods \(\d+ units; %d rods stored before\)" % stored)
        st = cu.status(store)
        self.assertEqual((st["done"], st["partial"]), (6, 0))
        self.assert_same(store)

    def test_a_failed_block_records_the_unsplit_failure(self):
        # dt_fraction = 3 is unstable: the task fails numerically. Its blocks fail (the first
        # one at least), the rest are dropped, and the task runs whole: the failure recorded,
        # the reason and every row are those of the unsplit run; the other task is unaffected.
        s = {"rodperc_sweep": 1, "name": "fails", "bed": {"n_bed": 400},
             "run": {"n_rods": 12, "t_end_T": 6, "trace_rods": 2},
             "tasks": [{"R": 7, "Lstar": 0.43, "n": 5, "seed": 1},
                       {"R": 7, "Lstar": 0.43, "n": 5, "seed": 2, "run": {"dt_fraction": 3}}]}
        plain = os.path.join(self.dir, "fails.json")
        with open(plain, "w") as fh:
            json.dump(s, fh)
        split = with_blocks(plain, os.path.join(self.dir, "fails_blocks.json"), 3)
        ref, store = os.path.join(self.dir, "fails_ref.h5"), os.path.join(self.dir, "fails_blocks.h5")
        r = cu.sweep(2, plain, ref)
        self.assertEqual(r.returncode, 4, r.stderr)  # finished, a task failed numerically
        r = cu.run(cu.mpirun_cmd(4, "sweep", split, "--store", store))
        self.assertEqual(r.returncode, 4, r.stderr)
        self.assertRegex(r.stderr, r"units 1 whole, \d+ blocks, 1 combines")
        st = cu.status(store)
        self.assertEqual((st["done"], st["failed"], st["partial"]), (1, 1, 0))
        for t, u in zip(cu.status(ref)["tasks"], st["tasks"]):
            self.assertEqual((t["id"], t["state"], t["detail"]), (u["id"], u["state"], u["detail"]))
        self.assertIn("runaway", st["tasks"][1]["detail"] + st["tasks"][0]["detail"])
        self.assert_same(store, cu.datasets(ref))

    def test_rods_per_block_is_checked(self):
        # (Not part of any task id: the split stores above hold the unsplit /tasks/id.)
        for bad in (-1, 2.5, "auto"):
            path = with_blocks(TINY, os.path.join(self.dir, "bad.json"), bad)
            r = cu.run([cu.BIN, "plan", path])
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("/run/rods_per_block", r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)

if __name__ == "__main__":
    unittest.main(verbosity=2)
