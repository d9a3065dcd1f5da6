"""A real install: `cmake --install` puts the binary, the Python package, the man pages and bash
completion under a prefix, and `cpack -G DEB` builds a Debian package that, unpacked into a
scratch root (dpkg -x), runs `rodperc --version` and a one-task run, and imports its Python
package from there (not from the clone)."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(__file__))
import campaign_util as cu  # noqa: E402

BUILD = os.path.dirname(os.path.abspath(cu.BIN))


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, env=cu.ENV, **kw)


class Install(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="rodperc_install_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def check_tree(self, root, binary):
        r = run([binary, "--version"])
        self.assertEqual(r.returncode, 0, r.stderr)
        want = run([cu.BIN, "--version"]).stdout
        self.assertEqual(r.stdout, want)
        for rel in ("share/man/man1/rodperc.1", "share/man/man1/rodperc-run.1", "share/man/man1/rodperc-sweep.1",
                    "share/bash-completion/completions/rodperc", "lib/python3/dist-packages/rodperc/__init__.py",
                    "lib/python3/dist-packages/rodperc/store.py"):
            self.assertTrue(any(os.path.exists(os.path.join(root, rel + z)) for z in ("", ".gz")), rel)
        # The installed package is imported, not the clone's.
        py = os.path.join(root, "lib/python3/dist-packages")
        r = subprocess.run(["/usr/bin/python3", "-c", "import rodperc; print(rodperc.__version__); print(rodperc.__file__)"],
                           capture_output=True, text=True, cwd=self.dir, env=dict(cu.ENV, PYTHONPATH=py))
        self.assertEqual(r.returncode, 0, r.stderr)
        version, where = r.stdout.split()
        self.assertTrue(want.startswith("rodperc %s+" % version), (version, want))
        self.assertTrue(os.path.realpath(where).startswith(os.path.realpath(py)), where)

    def test_cmake_install_into_a_prefix(self):
        prefix = os.path.join(self.dir, "prefix")
        r = run(["cmake", "--install", BUILD, "--prefix", prefix])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.check_tree(prefix, os.path.join(prefix, "bin", "rodperc"))
        # The man page is the --help text.
        page = run(["man", "-l", os.path.join(prefix, "share/man/man1/rodperc-run.1")]).stdout
        self.assertIn("--Lstar", page)
        self.assertIn("rodperc-run", page)
        # Completion: the commands, then a command's options, from the binary's own help.
        comp = os.path.join(prefix, "share/bash-completion/completions/rodperc")
        script = ('source %s; COMP_WORDS=(%s ru); COMP_CWORD=1; _rodperc; echo "${COMPREPLY[*]}"; '
                  'COMP_WORDS=(%s run --Ls); COMP_CWORD=2; _rodperc; echo "${COMPREPLY[*]}"')
        b = os.path.join(prefix, "bin", "rodperc")
        out = run(["bash", "-c", script % (comp, b, b)]).stdout.splitlines()
        self.assertEqual(out[0], "run", out)
        self.assertEqual(out[1], "--Lstar", out)

    def test_debian_package_unpacked_runs_a_task(self):
        pkg = os.path.join(self.dir, "pkg")
        r = run(["cpack", "-G", "DEB", "--config", os.path.join(BUILD, "CPackConfig.cmake"), "-B", pkg])
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        debs = [f for f in os.listdir(pkg) if f.endswith(".deb")]
        self.assertEqual(len(debs), 1, os.listdir(pkg))
        deb = os.path.join(pkg, debs[0])
        depends = run(["dpkg-deb", "-f", deb, "Depends"]).stdout
        self.assertIn("libhdf5", depends)  # the shared libraries it links, found by dpkg-shlibdeps
        root = os.path.join(self.dir, "root")
        r = run(["dpkg", "-x", deb, root])
        self.assertEqual(r.returncode, 0, r.stderr)
        binary = os.path.join(root, "usr", "bin", "rodperc")
        self.check_tree(os.path.join(root, "usr"), binary)
        bed = os.path.join(self.dir, "bed.txt")
        with open(bed, "w") as f:
            f.write("box 6 6 6\n")
            for i in range(4):
                for j in range(4):
                    for k in range(4):
                        f.write("%g %g %g\n" % (0.75 + 1.5 * i, 0.75 + 1.5 * j, -0.75 - 1.5 * k))
        one = os.path.join(self.dir, "one.h5")
        r = run([binary, "run", "--bed", bed, "--R", "7", "--Lstar", "0.43", "--rods", "4", "--t-end", "1",
                 "--out", one, "--quiet"])
        self.assertEqual(r.returncode, 0, r.stderr)
        r = run([binary, "summary", one, "--json"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('"rods"', r.stdout)


if __name__ == "__main__":
    unittest.main(verbosity=2)
