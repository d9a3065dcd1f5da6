"""Shared fixture of tests/py/test_store_writers.py and test_store_limits.py: a store that no command can break. One writer at a time (a second sweep, a resume
or an index during a sweep is refused with one line naming the holder), a full disk is a clear
refusal up front or a clean stop (never failed tasks, a hang or a segfault), run/bed never
replace files silently, the documented stop signals, and every bad input of the table below
refused with the documented exit code and one line that names the problem.

Each case here failed on the code before the writer lock and the space checks."""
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


class StoreSafetyBase(unittest.TestCase):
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
        # Three times as long, for the tests where several commands must meet a running sweep
        # (on an idle machine the slow one can end before the last of them starts).
        slower = json.loads(json.dumps(cls.tiny))
        slower["run"] = {"n_rods": 96, "t_end_T": 48}
        cls.slower = write_json(os.path.join(cls.dir, "slower.json"), slower)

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

    def assert_equals_reference_slow(self, store):
        # h5py and h5dump open it, every task verifies.
        with h5py.File(store, "r") as f:
            self.assertIn("tasks", f)
        self.assertEqual(subprocess.run(["h5dump", "-H", store], capture_output=True).returncode, 0)
        st = cu.status(store)
        self.assertEqual(st["corrupt"], 0)
