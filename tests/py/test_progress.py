"""Long work says where it is also outside a terminal (a batch job's log): `rodperc bed --seed`
and `rodperc run` building a bed print progress lines to stderr at the batch cadence
(RODPERC_PROGRESS_INTERVAL_S here, 30 s by default) and, with --log FILE, append them with UTC
time stamps; a --log that is a link or a store is refused and left as it was."""
import hashlib
import os
import re
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402

STAMP = re.compile(r"^\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC rodperc (bed|run): ")


def run(*args, **env):
    return subprocess.run([cu.BIN, *args], capture_output=True, text=True, env=dict(cu.ENV, **env),
                          stdin=subprocess.DEVNULL)


class Progress(unittest.TestCase):
    def setUp(self):
        self.dir = cu.tmpdir()

    def test_bed_build_reports_and_logs(self):
        out, log = os.path.join(self.dir, "b.h5"), os.path.join(self.dir, "b.log")
        r = run("bed", "--seed", "2", "--n-bed", "1200", "--out", out, "--log", log,
                RODPERC_PROGRESS_INTERVAL_S="0.3")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = [l for l in r.stderr.splitlines() if l.startswith("rodperc bed: ")]
        self.assertGreaterEqual(len(lines), 4, r.stderr)  # start, stages on the way, the end
        self.assertTrue(any("relax_max" in l for l in lines), r.stderr)
        self.assertIn("built in", lines[-1])
        with open(log) as f:
            logged = f.read().splitlines()
        self.assertEqual(len(logged), len(lines))
        for l in logged:
            self.assertRegex(l, STAMP)
        # Appended, not replaced.
        r = run("bed", "--seed", "2", "--n-bed", "1200", "--out", out, "--force", "--log", log,
                RODPERC_PROGRESS_INTERVAL_S="100")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(log) as f:
            self.assertEqual(f.read().splitlines()[:len(logged)], logged)

    def test_quiet_stays_quiet_but_logs(self):
        out, log = os.path.join(self.dir, "q.h5"), os.path.join(self.dir, "q.log")
        r = run("bed", "--seed", "2", "--n-bed", "300", "--out", out, "--quiet", "--log", log)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(r.stderr, "")
        with open(log) as f:
            self.assertTrue(all(STAMP.match(l) for l in f.read().splitlines()))

    def test_run_building_its_bed_reports_the_bed_and_the_rods(self):
        out = os.path.join(self.dir, "one.h5")
        r = run("run", "--R", "7", "--Lstar", "0.43", "--rods", "3", "--t-end", "1", "--n-bed", "300",
                "--out", out, RODPERC_PROGRESS_INTERVAL_S="0")
        self.assertEqual(r.returncode, 0, r.stderr)
        lines = [l for l in r.stderr.splitlines() if l.startswith("rodperc run: ")]
        self.assertTrue(any("building the bed" in l for l in lines), r.stderr)
        self.assertTrue(any("bed built in" in l for l in lines), r.stderr)
        self.assertTrue(any(l.startswith("rodperc run: 3/3 rods") for l in lines), r.stderr)

    def test_a_log_that_is_a_link_or_a_store_is_refused(self):
        store = os.path.join(self.dir, "s.h5")
        r = run("bed", "--seed", "2", "--n-bed", "300", "--out", store, "--quiet")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(store, "rb") as f:
            before = hashlib.sha256(f.read()).hexdigest()
        link = os.path.join(self.dir, "l.log")
        os.symlink("s.h5", link)
        for log, why in ((link, "symbolic link"), (store, "never written into a store")):
            r = run("bed", "--seed", "2", "--n-bed", "300", "--out", os.path.join(self.dir, "x.h5"), "--log", log)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn(why, r.stderr)
            self.assertFalse(os.path.exists(os.path.join(self.dir, "x.h5")))
        with open(store, "rb") as f:
            self.assertEqual(hashlib.sha256(f.read()).hexdigest(), before)


if __name__ == "__main__":
    unittest.main(verbosity=2)
