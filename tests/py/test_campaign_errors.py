"""Bad input gets a clear error (exit 2), a message naming the problem, and changes nothing;
a task that fails numerically is recorded as failed and the sweep completes the others."""
import json
import os
import shutil
import sys
import unittest

import h5py

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402
from safety_base import write_json  # noqa: E402

TINY = cu.sweep_file("tiny.json")


class BadInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()
        cls.good = os.path.join(cls.dir, "good.h5")
        r = cu.sweep(3, TINY, cls.good)
        assert r.returncode == 0, r.stderr
        with open(TINY) as f:
            cls.tiny = json.load(f)

    def copy_of_good(self, name):
        p = os.path.join(self.dir, name)
        shutil.copy(self.good, p)
        return p

    def expect_refused(self, result, *needles, code=2):
        self.assertEqual(result.returncode, code, result.stderr)
        lines = [l for l in result.stderr.splitlines() if l.startswith("rodperc:")]
        self.assertEqual(len(lines), 1, result.stderr)  # one clear line, printed once
        for n in needles:
            self.assertIn(n, lines[0])

    def test_unknown_key(self):
        bad = dict(self.tiny, colour="blue")
        r = cu.sweep(2, write_json(os.path.join(self.dir, "unknown.json"), bad), os.path.join(self.dir, "u.h5"))
        self.expect_refused(r, "colour")
        self.assertFalse(os.path.exists(os.path.join(self.dir, "u.h5")))

    def test_wrong_type_and_out_of_range(self):
        bad = json.loads(json.dumps(self.tiny))
        bad["grid"]["R"] = [7, 0.5]
        r = cu.sweep(2, write_json(os.path.join(self.dir, "range.json"), bad), os.path.join(self.dir, "r.h5"))
        self.expect_refused(r, "/grid/R/1")
        bad = json.loads(json.dumps(self.tiny))
        bad["run"]["n_rods"] = "many"
        r = cu.sweep(2, write_json(os.path.join(self.dir, "type.json"), bad), os.path.join(self.dir, "t.h5"))
        self.expect_refused(r, "/run/n_rods")
        r = cu.run([cu.BIN, "plan", os.path.join(self.dir, "type.json")])
        self.expect_refused(r, "/run/n_rods")

    def test_unwritable_store(self):
        r = cu.sweep(2, TINY, "/nonexistent-dir/x.h5")
        self.expect_refused(r, "/nonexistent-dir")

    def test_foreign_files(self):
        text = os.path.join(self.dir, "notes.h5")
        with open(text, "w") as f:
            f.write("not a store\n")
        before = cu.file_digest(text)
        self.expect_refused(cu.sweep(2, TINY, text), text)
        self.assertEqual(cu.file_digest(text), before)
        foreign = os.path.join(self.dir, "foreign.h5")
        with h5py.File(foreign, "w") as f:
            f["x"] = [1, 2, 3]
        before = cu.file_digest(foreign)
        self.expect_refused(cu.sweep(2, TINY, foreign), "rodperc store")
        self.assertEqual(cu.file_digest(foreign), before)

    def test_incompatible_version(self):
        p = self.copy_of_good("version.h5")
        with h5py.File(p, "r+") as f:
            f.attrs["format_version"] = 99
        before = cu.file_digest(p)
        self.expect_refused(cu.sweep(2, TINY, p), "version")
        self.expect_refused(cu.run(cu.mpirun_cmd(2, "sweep", "--resume", p)), "version")
        self.assertEqual(cu.file_digest(p), before)

    def test_resume_with_changed_sweep(self):
        p = self.copy_of_good("changed.h5")
        before = cu.file_digest(p)
        changed = json.loads(json.dumps(self.tiny))
        changed["run"]["t_end_T"] = 9
        r = cu.sweep(2, write_json(os.path.join(self.dir, "changed.json"), changed), p)
        self.expect_refused(r, "/run/t_end_T", "8", "9")
        self.assertEqual(cu.file_digest(p), before)

    def test_corrupted_file(self):
        p = self.copy_of_good("corrupt.h5")
        with open(p, "r+b") as f:
            f.write(b"\0" * 4096)  # destroys the superblock
        before = cu.file_digest(p)
        self.expect_refused(cu.sweep(2, TINY, p), p)
        r = cu.run([cu.BIN, "status", p])
        self.assertIn(r.returncode, (1, 2), r.stderr)
        self.assertIn(p, r.stderr)
        self.assertEqual(cu.file_digest(p), before)

    def test_more_ranks_than_rods(self):
        # More workers than tasks splits the tasks into blocks of rods (test_campaign_blocks.py);
        # more workers than rods would leave one idle for ever.
        spec = dict(self.tiny, run=dict(self.tiny["run"], n_rods=1, trace_rods=0))
        spec.pop("grid")  # the 2 explicit tasks: 2 rods in all
        sweep = os.path.join(self.dir, "two_rods.json")
        with open(sweep, "w") as f:
            json.dump(spec, f)
        path = os.path.join(self.dir, "ranks.h5")
        r = cu.sweep(4, sweep, path)  # 3 workers, 2 rods: at most 3 ranks
        self.expect_refused(r, "4 ranks", "2 rods", "at most 3 ranks")
        self.assertFalse(os.path.exists(path))

    def test_single_rank_runs_everything(self):
        path = os.path.join(self.dir, "single.h5")
        r = cu.sweep(1, TINY, path)
        self.assertEqual(r.returncode, 0, r.stderr)
        st = cu.status(path)
        self.assertEqual(st["done"], 6)

    def test_plan_counts_and_writes_nothing(self):
        before = set(os.listdir(self.dir))
        r = cu.run([cu.BIN, "plan", TINY, "--json"])
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout)
        self.assertEqual(j["tasks"], 6)
        self.assertEqual(len(j["beds"]), 2)
        self.assertGreater(j["core_hours"], 0)
        self.assertGreater(j["ns_per_rod_step"], 0)
        self.assertEqual(set(os.listdir(self.dir)), before)


class FailedTasks(unittest.TestCase):
    def test_numerical_failure_is_recorded_and_the_rest_completes(self):
        d = cu.tmpdir()
        spec = {
            "name": "one-fails", "bed": {"n_bed": 300}, "run": {"n_rods": 8, "t_end_T": 4},
            "tasks": [{"R": 7, "Lstar": 0.43, "seed": 1},
                      {"R": 7, "Lstar": 1.0, "seed": 1, "run": {"dt_fraction": 30}},
                      {"R": 7, "A": 1, "n": 1, "seed": 1}],
        }
        store = os.path.join(d, "fails.h5")
        r = cu.sweep(3, write_json(os.path.join(d, "fails.json"), spec), store)
        self.assertEqual(r.returncode, 4, r.stderr)  # finished, some tasks failed
        st = cu.status(store)
        self.assertEqual(st["done"], 2)
        self.assertEqual(st["failed"], 1)
        failed = [t for t in st["tasks"] if t["state"] == "failed"]
        self.assertIn("runaway", failed[0]["detail"])
        # A resume reruns nothing unless asked to retry failed tasks.
        r = cu.sweep(2, os.path.join(d, "fails.json"), store)
        self.assertEqual(r.returncode, 4, r.stderr)
        self.assertEqual(cu.status(store)["failed"], 1)
        # Pending manifest lists the failed task for resubmission.
        man = os.path.join(d, "pending.json")
        r = cu.run([cu.BIN, "status", store, "--pending-manifest", man])
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(man) as f:
            m = json.load(f)
        self.assertEqual(len(m["tasks"]), 1)
        self.assertEqual(m["tasks"][0]["id"], failed[0]["id"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
