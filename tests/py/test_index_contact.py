"""The index never pools the two contact laws: `rodperc index` refuses a store whose tasks mix
Hooke and Hertz (exit 2, naming /tasks/contact) and leaves it untouched, indexes a store of one
law and records that law as the /index attribute `contact`."""
import json
import os
import shutil
import sys
import unittest

import h5py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_util as cu  # noqa: E402


def sweep(path, tasks):
    with open(path, "w") as f:
        json.dump({"name": "contact", "bed": {"n_bed": 200},
                   "run": {"n_rods": 4, "t_end_T": 2}, "tasks": tasks}, f)


class IndexContact(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = cu.tmpdir()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def store(self, name, tasks):
        spec = os.path.join(self.dir, name + ".json")
        sweep(spec, tasks)
        path = os.path.join(self.dir, name + ".h5")
        r = cu.sweep(1, spec, path)
        self.assertEqual(r.returncode, 0, r.stderr)
        return path

    def test_mixed_laws_are_refused_and_the_store_kept(self):
        path = self.store("mixed", [
            {"R": 7, "A": 3.01, "n": 5, "seed": 1},
            {"R": 7, "A": 3.01, "n": 5, "seed": 2, "run": {"contact": "hertz"}}])
        before = cu.file_digest(path)
        r = cu.run([cu.BIN, "index", path, "--quiet"])
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("/tasks/contact", r.stderr)
        self.assertEqual(cu.file_digest(path), before)

    def test_one_law_is_indexed_and_recorded(self):
        for law in ("hooke", "hertz"):
            path = self.store("only_" + law, [
                {"R": 7, "A": 3.01, "n": 5, "seed": s, "run": {"contact": law}} for s in (1, 2)])
            r = cu.run([cu.BIN, "index", path, "--quiet"])
            self.assertEqual(r.returncode, 0, r.stderr)
            with h5py.File(path, "r") as f:
                attr = f["index"].attrs["contact"]
                self.assertEqual(attr.decode() if isinstance(attr, bytes) else attr, law)


if __name__ == "__main__":
    unittest.main()
