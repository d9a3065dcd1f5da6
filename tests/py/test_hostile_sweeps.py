"""Hostile and extreme sweep files through the CLI: each one is refused with exit code 2 and one
line naming the file and the JSON path, or accepted as documented, and never crashes, hangs or
changes a file. One test per case; each failed on the code before (a stack overflow, a task id
that depended on the sign of zero, a seed message that contradicted itself, a plan that never
finished). Every test checks that the files its scratch directory held before are byte for byte
unchanged afterwards."""
import json
import os
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402
from safety_base import rodperc_lines  # noqa: E402

TINY = cu.sweep_file("tiny.json")

# One small task: a bed of 30 spheres and 2 rods for 0.5 T (about a second).
ONE_TASK = ('{"name": "one", "bed": {"n_bed": 30}, "run": {"n_rods": 2, "t_end_T": 0.5, "mu": %s},'
            ' "grid": {"R": [7], "Lstar": [0.43]}}')


class HostileSweeps(unittest.TestCase):
    def setUp(self):
        self.dir = cu.tmpdir()
        # Files that no command of a test may touch: a sweep, a manifest and a text file.
        with open(TINY) as f:
            self.write("tiny.json", f.read())
        r = cu.run([cu.BIN, "plan", TINY, "--manifest", os.path.join(self.dir, "tiny.manifest")])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.write("notes.txt", "not rodperc's\n")
        self.before = self.digests()

    def tearDown(self):
        after = self.digests()
        for name, digest in self.before.items():
            self.assertEqual(after.get(name), digest, name + " was changed or removed")

    def digests(self):
        return {n: cu.file_digest(os.path.join(self.dir, n)) for n in sorted(os.listdir(self.dir))
                if os.path.isfile(os.path.join(self.dir, n))}

    def write(self, name, text):
        p = os.path.join(self.dir, name)
        with open(p, "w") as f:
            f.write(text)
        return p

    def expect_refused(self, r, *needles):
        err = r.stderr[:2000]  # in failure messages: the old code printed 200 kB lines
        self.assertEqual(r.returncode, 2, err)  # not a signal (negative), not 1
        lines = rodperc_lines(r.stderr)
        self.assertEqual(len(lines), 1, err)
        self.assertEqual(r.stderr.count("\n"), 1, err)  # nothing but that line
        self.assertLess(len(lines[0]), 400, err)
        for n in needles:
            self.assertIn(n, lines[0])
        return lines[0]

    def test_nested_100000_levels_is_one_line_not_a_crash(self):
        # Balanced, it parsed and then overflowed the stack while the message previewed it
        # (SIGSEGV); unterminated, it gave a syntax error of 200 kB on one line.
        for name, text in (("deep.json", "[" * 100000 + "]" * 100000),
                           ("open.json", "[" * 100000)):
            deep = self.write(name, text)
            self.expect_refused(cu.run([cu.BIN, "plan", deep], timeout=60),
                                name, ": /0/0/0/0", "at most 64")
        deep = os.path.join(self.dir, "deep.json")
        store = os.path.join(self.dir, "deep.h5")
        r = cu.run(cu.mpirun_cmd(2, "sweep", deep, "--store", store, "--quiet"), timeout=60)
        self.assertEqual(r.returncode, 2, r.stderr[:2000])
        self.assertEqual(len(rodperc_lines(r.stderr)), 1, r.stderr[:2000])
        self.assertFalse(os.path.exists(store))
        # The same limit guards the manifest reader.
        r = cu.run(cu.mpirun_cmd(2, "sweep", "--manifest", deep, "--store", store, "--quiet"),
                   timeout=60)
        self.assertEqual(r.returncode, 2, r.stderr[:2000])
        self.assertIn("at most 64", rodperc_lines(r.stderr)[0][:2000])
        self.assertFalse(os.path.exists(store))

    def test_minus_zero_mu_is_the_task_of_mu_zero(self):
        zero = self.write("zero.json", ONE_TASK % "0")
        minus = self.write("minus.json", ONE_TASK % "-0.0")
        for sweep in (zero, minus):
            r = cu.run([cu.BIN, "plan", sweep, "--manifest", sweep + ".manifest"])
            self.assertEqual(r.returncode, 0, r.stderr)
        # The same tasks, ids and canonical sweep: the manifests are the same bytes.
        with open(zero + ".manifest") as f:
            ids = [t["id"] for t in json.load(f)["tasks"]]
        self.assertEqual(cu.file_digest(zero + ".manifest"), cu.file_digest(minus + ".manifest"))
        # A store of mu = 0 resumes from the -0 sweep: nothing differs, nothing reruns.
        store = os.path.join(self.dir, "zero.h5")
        r = cu.sweep(2, zero, store, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        stored = cu.file_digest(store)
        r = cu.sweep(2, minus, store, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        st = cu.status(store)
        self.assertEqual([t["id"] for t in st["tasks"]], ids)
        self.assertEqual([t["attempts"] for t in st["tasks"]], [1] * len(ids))
        self.assertEqual(cu.file_digest(store), stored)
        # rodperc run --mu -0 is the task of --mu 0.
        run_ids = []
        for mu in ("0", "-0"):
            out = os.path.join(self.dir, "run_mu%s.h5" % mu)
            r = cu.run([cu.BIN, "run", "--R", "7", "--A", "3.01", "--rods", "1", "--t-end", "0.5",
                        "--n-bed", "30", "--mu", mu, "--out", out, "--quiet"], timeout=120)
            self.assertEqual(r.returncode, 0, r.stderr)
            run_ids.append([t["id"] for t in cu.status(out)["tasks"]])
        self.assertEqual(run_ids[0], run_ids[1])

    def test_seed_minus_zero_is_seed_zero_and_messages_agree(self):
        ok = self.write("seeds.json", '{"grid": {"R": [7], "Lstar": [0.43], "seeds": [-0, 2]}}')
        r = cu.run([cu.BIN, "plan", ok, "--json", "--rate", "30"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(b["seed"] for b in json.loads(r.stdout)["beds"]), [0, 2])
        bad = self.write("neg.json", '{"grid": {"R": [7], "Lstar": [0.43], "seeds": [2, -3]}}')
        line = self.expect_refused(cu.run([cu.BIN, "plan", bad]), "neg.json", "/grid/seeds/1",
                                   "seed = -3 is invalid: seed must be >= 0")
        self.assertNotIn("seed = 0", line)

    def test_plan_of_100000_seeds_is_fast_and_states_its_memory(self):
        # 10^6 (the validator's maximum, about 16 s and 2.2 GB) is in bench/plan_scaling.sh;
        # 10^5 here keeps the suite short.
        sweep = self.write("many.json", '{"bed": {"n_bed": 30}, "run": {"n_rods": 1, "t_end_T": 1},'
                                        ' "grid": {"R": [7], "Lstar": [0.43],'
                                        ' "seeds": {"count": 100000}}}')
        t0 = time.time()
        r = cu.run([cu.BIN, "plan", sweep, "--json", "--rate", "30", "--store", self.dir],
                   timeout=120)
        wall = time.time() - t0
        self.assertEqual(r.returncode, 0, r.stderr)
        j = json.loads(r.stdout)
        self.assertEqual(j["tasks"], 100000)
        self.assertEqual(len(j["beds"]), 100000)
        self.assertGreater(j["plan_peak_memory_bytes"], 0)
        self.assertLess(wall, 60)
        r = cu.run([cu.BIN, "plan", sweep, "--rate", "30", "--store", self.dir], timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("peak memory", r.stdout.splitlines()[-1])


if __name__ == "__main__":
    unittest.main()
