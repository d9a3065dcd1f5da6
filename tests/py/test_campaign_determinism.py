"""Bit-identical results for the same sweep at -n 1, 2, 3 and 5, and no duplicates."""
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402


class Determinism(unittest.TestCase):
    def test_same_results_at_every_rank_count(self):
        d = cu.tmpdir()
        stores = {}
        for n in (2, 3, 5, 1):
            path = os.path.join(d, "n%d.h5" % n)
            r = cu.sweep(n, cu.sweep_file("tiny.json"), path)
            self.assertEqual(r.returncode, 0, r.stderr)
            st = cu.status(path)
            self.assertEqual(st["done"], st["total"])
            self.assertEqual(st["pending"] + st["failed"] + st["corrupt"], 0)
            for t in st["tasks"]:
                self.assertEqual(t["attempts"], 1, t)  # every task ran exactly once
            stores[n] = cu.datasets(path)
        ref = stores[2]
        self.assertGreater(len(ref), 40)
        for n in (3, 5, 1):
            self.assertEqual(sorted(stores[n]), sorted(ref))
            for name in ref:
                self.assertEqual(stores[n][name], ref[name], "%s differs at -n %d" % (name, n))

    def test_master_and_worker_ranks_differ(self):
        # The rank that wrote each task is recorded (not hashed): with 3 ranks, workers 1 and 2.
        d = cu.tmpdir()
        path = os.path.join(d, "ranks.h5")
        self.assertEqual(cu.sweep(3, cu.sweep_file("tiny.json"), path).returncode, 0)
        import h5py
        with h5py.File(path, "r") as f:
            ranks = set(int(x) for x in f["/tasks/rank"][()])
        self.assertTrue(ranks <= {1, 2}, ranks)


    def test_master_reports_its_dispatch_cost(self):
        # Without --quiet the master's closing line counts every assignment (bench/master_ceiling.sh
        # reads it): one per task, two messages per assignment plus one report and one stop per worker.
        import re
        d = cu.tmpdir()
        path = os.path.join(d, "stats.h5")
        r = cu.run(cu.mpirun_cmd(3, "sweep", cu.sweep_file("tiny.json"), "--store", path))
        self.assertEqual(r.returncode, 0, r.stderr)
        total = cu.status(path)["total"]
        m = re.search(r"master: (\d+) assignments, (\d+) messages in ([0-9.]+) s \(([0-9.e+-]+) assignments/s, "
                      r"as fast as the workers finish them\), ([0-9.]+) s CPU \(([0-9.e+-]+) us per assignment",
                      r.stderr)
        self.assertIsNotNone(m, r.stderr)
        self.assertEqual(int(m.group(1)), total)
        self.assertEqual(int(m.group(2)), 2 * total + 2 * 2)
        # The rates are the counts over the times, with their significant digits on a small campaign (it read
        # "0 assignments/s" when a few assignments took seconds).
        self.assertAlmostEqual(float(m.group(4)), total / float(m.group(3)), delta=0.01 * total / float(m.group(3)) + 1e-9)
        self.assertGreater(float(m.group(4)), 0)
        # The CPU time is printed to 1 ms: the per-assignment figure agrees to that rounding.
        self.assertAlmostEqual(float(m.group(6)), float(m.group(5)) / total * 1e6,
                               delta=0.01 * float(m.group(6)) + 0.0005 / total * 1e6)


class MasterIdles(unittest.TestCase):
    def test_master_does_not_spin_while_workers_compute(self):
        import json, signal, subprocess, time
        d = cu.tmpdir()
        spec = os.path.join(d, "long.json")
        # Long enough (tens of seconds) that the job is still computing when measured.
        tasks = [{"R": 7, "Lstar": round(0.30 + 0.01 * i, 2), "n": 5, "seed": 1} for i in range(8)]
        with open(spec, "w") as f:
            json.dump({"name": "long", "bed": {"n_bed": 300}, "run": {"n_rods": 100, "t_end_T": 150},
                       "tasks": tasks}, f)
        p = subprocess.Popen(cu.mpirun_cmd(3, "sweep", spec, "--store", os.path.join(d, "s.h5"), "--quiet"),
                             env=cu.ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
        try:
            def ranks():
                out = subprocess.run(["pgrep", "-s", str(os.getpgid(p.pid)), "-x", "rodperc"],
                                     capture_output=True, text=True).stdout.split()
                return sorted(int(x) for x in out)
            def cpu_s(pid):
                with open("/proc/%d/stat" % pid) as f:
                    fields = f.read().rsplit(")", 1)[1].split()
                return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
            t0 = time.time()
            while len(ranks()) < 3 and time.time() - t0 < 60:
                time.sleep(0.1)
            time.sleep(3.0)  # past start-up: beds are built, tasks run
            pids = ranks()
            self.assertEqual(len(pids), 3)
            master = pids[0]  # mpirun starts rank 0 first
            before = [cpu_s(x) for x in pids]
            time.sleep(3.0)
            self.assertIsNone(p.poll(), "the sweep ended before the measurement")
            after = [cpu_s(x) for x in pids]
            used = [a - b for a, b in zip(after, before)]
            # Workers compute; the master sleeps between polls (Open MPI's blocking calls spin).
            self.assertLess(used[0], 0.3, "master used %.2f s of CPU in 3 s: %s" % (used[0], used))
            self.assertGreater(max(used[1:]), 0.5, used)  # workers busy (even on a loaded machine)
        finally:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


if __name__ == "__main__":
    unittest.main(verbosity=2)
