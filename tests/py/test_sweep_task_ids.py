"""The task ids and the canonical form of every shipped sweep (sweeps/**/*.json) are those the
stores written from them hold: a store resumes only when its tasks' ids and its canonical sweep
are what `rodperc plan` gives now. sweep_task_ids.json was written by the rodperc before the
parameter tables (and before run.contact existed); a change of the canonical inputs (a new
parameter entering every id, a renamed key, a default moved) fails here.

A sweep file edited on purpose gets new ids, and stores of the old file no longer resume with
it: then RODPERC_UPDATE_TASK_IDS=1 rewrites the expected ids of the sweeps that changed."""
import glob
import hashlib
import json
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402

EXPECTED = os.path.join(os.path.dirname(__file__), "sweep_task_ids.json")


def canonical_digest(sweep):
    return hashlib.sha256(json.dumps(sweep, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def write_expected(d):
    items = sorted(d.items())
    with open(EXPECTED, "w") as fh:
        fh.write("{\n")
        for i, (k, v) in enumerate(items):
            fh.write('  %s: {"sweep_sha256": "%s",\n    "ids": %s}%s\n'
                     % (json.dumps(k), v["sweep_sha256"], json.dumps(v["ids"]), "," if i + 1 < len(items) else ""))
        fh.write("}\n")


class ShippedSweepTaskIds(unittest.TestCase):
    def plan_all(self, root, tmp):
        found = {}
        for path in sorted(glob.glob(os.path.join(root, "**", "*.json"), recursive=True)):
            rel = os.path.relpath(path, root)
            manifest = os.path.join(tmp, rel.replace(os.sep, "_") + ".manifest")
            r = cu.run([cu.BIN, "plan", path, "--manifest", manifest, "--rate", "30"])
            self.assertEqual(r.returncode, 0, "%s: %s" % (rel, r.stderr))
            with open(manifest) as fh:
                m = json.load(fh)
            found[rel] = {"sweep_sha256": canonical_digest(m["sweep"]), "ids": [t["id"] for t in m["tasks"]]}
        return found

    def test_every_shipped_sweep_keeps_its_task_ids_and_canonical_form(self):
        with open(EXPECTED) as fh:
            expected = json.load(fh)
        with tempfile.TemporaryDirectory(prefix="rodperc_py_") as tmp:
            found = self.plan_all(os.path.join(cu.SRC, "sweeps"), tmp)
        if os.environ.get("RODPERC_UPDATE_TASK_IDS"):
            write_expected(found)
            self.skipTest("rewrote " + EXPECTED)
        self.assertEqual(sorted(found), sorted(expected), "the shipped sweeps and %s list different files" % EXPECTED)
        for rel in sorted(found):
            with self.subTest(sweep=rel):
                self.assertEqual(found[rel]["ids"], expected[rel]["ids"],
                                 "sweeps/%s: the task ids changed; stores written from it would not resume" % rel)
                self.assertEqual(found[rel]["sweep_sha256"], expected[rel]["sweep_sha256"],
                                 "sweeps/%s: its canonical form changed; stores written from it would not resume" % rel)


if __name__ == "__main__":
    unittest.main()
