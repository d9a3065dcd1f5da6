"""ARCHITECTURE.md kept true by the code.

1. The table "Folders and what each may use": every `#include` in src/<folder>/ names the
   folder's own headers, a folder of its "may use" column or a library named there; each folder
   named there comes in a row above (the one-way data flow: nothing includes a layer further
   up); and, the other way, every folder and library named is included somewhere in the folder,
   so the table never claims a dependency that is gone. `everything above` (cli) may use every
   row above it and its libraries.
2. The recipe "How to add an observable": every path in backquotes exists (a glob matches a
   file), every `/dataset` is in docs/store_layout.md, and every identifier occurs, as a word, in
   a file of the paths named in the same step (a folder: any file under it).

Reads the source tree only (RODPERC_SOURCE_DIR, else the checkout this file is in).
"""
import glob
import os
import re
import sys
import unittest

SRC = os.environ.get("RODPERC_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))

# The libraries a "may use" cell can name, and the angle includes that are theirs. Every other
# angle include (the C++ and C standard libraries, POSIX) is the system's and always allowed.
LIBRARIES = {
    "HDF5": re.compile(r"^(hdf5\.h|H5[A-Za-z]*\.h)$"),
    "MPI": re.compile(r"^mpi\.h$"),
    "nlohmann-json": re.compile(r"^nlohmann/"),
    "Eigen": re.compile(r"^(Eigen|unsupported/Eigen)/"),
    "CGAL": re.compile(r"^CGAL/"),
    "libxxhash": re.compile(r"^xxhash\.h$"),
    "xsimd": re.compile(r"^xsimd/"),
}
SYSTEM = "std"
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
SOURCE_EXT = (".hpp", ".cpp", ".h", ".hpp.in", ".cpp.in")


def read(path):
    with open(path, encoding="utf-8") as fh:
        return fh.read()


def section(doc, title):
    """The text of the `## title` section of a markdown document."""
    m = re.search(r"^## %s\n(.*?)(?=^## |\Z)" % re.escape(title), doc, re.M | re.S)
    if not m:
        raise AssertionError("ARCHITECTURE.md has no section '## %s'" % title)
    return m.group(1)


def folder_table(doc):
    """[(folder, [may-use words])] of the src/ rows, in table order."""
    rows = []
    for line in section(doc, "Folders and what each may use").splitlines():
        m = re.match(r"^\|\s*`src/([a-z_]+)`\s*\|.*\|\s*([^|]*?)\s*\|\s*$", line)
        if m:
            # "dem types", "CGAL (private)": the first word names the folder or library.
            uses = [item.strip().split()[0] for item in m.group(2).split(",") if item.strip()]
            rows.append((m.group(1), uses))
    return rows


def source_files(folder):
    out = []
    for root, _, files in os.walk(folder):
        out += [os.path.join(root, f) for f in sorted(files) if f.endswith(SOURCE_EXT)]
    return sorted(out)


def includes_of(folder):
    """{(kind, name): [files]}: kind 'folder' for "folder/...", 'library' or 'system' for <...>,
    'bare' for a quoted include without a folder."""
    found = {}
    for path in source_files(folder):
        rel = os.path.relpath(path, SRC)
        for quote, name in INCLUDE.findall(read(path)):
            if quote == '"':
                key = ("folder", name.split("/")[0]) if "/" in name else ("bare", name)
            else:
                lib = next((k for k, rx in LIBRARIES.items() if rx.search(name)), None)
                key = ("library", lib) if lib else ("system", name)
            found.setdefault(key, []).append("%s: #include %s%s%s" % (rel, quote, name, ">" if quote == "<" else '"'))
    return found


class FolderTableTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.rows = folder_table(read(os.path.join(SRC, "ARCHITECTURE.md")))
        cls.folders = [f for f, _ in cls.rows]

    def test_one_version_for_the_binary_and_the_python_package(self):
        import re
        import subprocess
        cmake = re.search(r"project\(rodperc VERSION ([0-9.]+)", read(os.path.join(SRC, "CMakeLists.txt"))).group(1)
        toml = re.search(r'^version = "([0-9.]+)"', read(os.path.join(SRC, "analysis", "pyproject.toml")), re.M).group(1)
        init = re.search(r'^__version__ = "([0-9.]+)"', read(os.path.join(SRC, "analysis", "rodperc", "__init__.py")),
                         re.M).group(1)
        cff = re.search(r'^version: "?([0-9.]+)"?', read(os.path.join(SRC, "CITATION.cff")), re.M).group(1)
        self.assertEqual({cmake, toml, init, cff}, {cmake}, "CMake %s, pyproject %s, __init__ %s, CITATION.cff %s"
                         % (cmake, toml, init, cff))
        out = subprocess.run([os.environ.get("RODPERC_BIN", "build/rodperc"), "--version"], capture_output=True,
                             text=True).stdout
        self.assertTrue(out.startswith("rodperc %s+" % cmake), out)

    def test_every_folder_of_src_has_a_row(self):
        present = sorted(d for d in os.listdir(os.path.join(SRC, "src"))
                         if os.path.isdir(os.path.join(SRC, "src", d)))
        self.assertEqual(sorted(self.folders), present, "the table's src/ rows and the folders of src/ differ")
        self.assertEqual(len(set(self.folders)), len(self.folders), "a folder has two rows")

    def test_may_use_names_known_folders_above_and_known_libraries(self):
        for i, (folder, uses) in enumerate(self.rows):
            for u in uses:
                if u in LIBRARIES or u == SYSTEM or (u == "everything" and folder == "cli"):
                    continue
                self.assertIn(u, self.folders, "src/%s may use '%s': neither a folder nor a known library (%s)"
                              % (folder, u, ", ".join(sorted(LIBRARIES))))
                self.assertLess(self.folders.index(u), i, "src/%s may use %s, whose row is below it: the table must "
                                "list the layers in the order of the one-way data flow" % (folder, u))

    def allowed(self, i):
        folder, uses = self.rows[i]
        if "everything" in uses:
            libs = set(u for _, us in self.rows[:i] for u in us if u in LIBRARIES) | set(
                u for u in uses if u in LIBRARIES)
            return set(self.folders[:i]), libs
        return set(u for u in uses if u in self.folders), set(u for u in uses if u in LIBRARIES)

    def test_every_include_is_allowed_by_its_row(self):
        bad = []
        for i, (folder, _) in enumerate(self.rows):
            dirs, libs = self.allowed(i)
            for (kind, name), where in sorted(includes_of(os.path.join(SRC, "src", folder)).items()):
                if kind == "folder" and name != folder and name not in dirs:
                    bad += ["src/%s may not use %s: %s" % (folder, name, w) for w in where]
                elif kind == "library" and name not in libs:
                    bad += ["src/%s may not use %s: %s" % (folder, name, w) for w in where]
                elif kind == "bare":
                    bad += ["src/%s: includes are rooted at src/ (\"folder/file.hpp\"): %s" % (folder, w)
                            for w in where]
        if bad:
            self.fail("\n" + "\n".join(bad) + "\n(fix the code, or ARCHITECTURE.md's table if the "
                      "dependency is meant)")

    def test_every_folder_and_library_named_is_used(self):
        stale = []
        for i, (folder, uses) in enumerate(self.rows):
            if "everything" in uses:
                continue
            inc = includes_of(os.path.join(SRC, "src", folder))
            for u in uses:
                kind = "folder" if u in self.folders else "library" if u in LIBRARIES else None
                if kind and (kind, u) not in inc:
                    stale.append("src/%s: the table says it uses %s, no file of it includes %s" % (folder, u, u))
        if stale:
            self.fail("\n" + "\n".join(stale) + "\n(remove it from ARCHITECTURE.md's table)")


IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(::[A-Za-z_][A-Za-z0-9_]*)*$")


def recipe_steps(doc):
    """[(step text)] of the numbered list of the observable recipe."""
    text = section(doc, "How to add an observable")
    steps = re.split(r"^\d+\.\s", text, flags=re.M)[1:]
    if len(steps) < 3:
        raise AssertionError("the recipe 'How to add an observable' has fewer than 3 numbered steps")
    return steps


def is_path(tok):
    return "/" in tok and not tok.startswith("/") and " " not in tok


def files_of(tok):
    """The files a path token names (a folder: every file under it; a glob: its matches)."""
    full = os.path.join(SRC, tok)
    if any(ch in tok for ch in "*?["):
        return sorted(p for p in glob.glob(full) if os.path.isfile(p))
    if os.path.isdir(full):
        out = []
        for root, _, files in os.walk(full):
            out += [os.path.join(root, f) for f in files if not f.endswith((".pyc",))]
        return sorted(out)
    return [full] if os.path.isfile(full) else []


class ObservableRecipeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.steps = recipe_steps(read(os.path.join(SRC, "ARCHITECTURE.md")))
        cls.layout = read(os.path.join(SRC, "docs", "store_layout.md"))

    def test_named_paths_exist_and_identifiers_occur_in_them(self):
        problems, checked = [], 0
        for n, step in enumerate(self.steps, 1):
            toks = re.findall(r"`([^`]+)`", step)
            paths = [t for t in toks if is_path(t)]
            scope = []
            for p in paths:
                f = files_of(p)
                if not f:
                    problems.append("step %d names `%s`, which does not exist" % (n, p))
                scope += f
            texts = {}
            for t in toks:
                if is_path(t):
                    continue
                checked += 1
                if t.startswith("/"):
                    if "`%s" % t not in self.layout and "`%s/" % t not in self.layout:
                        problems.append("step %d names the dataset `%s`, not in docs/store_layout.md" % (n, t))
                    continue
                if not IDENT.match(t):
                    problems.append("step %d: `%s` is neither a path, a /dataset nor an identifier (the test "
                                    "cannot check it)" % (n, t))
                    continue
                if not scope:
                    problems.append("step %d names `%s` but no path to find it in" % (n, t))
                    continue
                parts = t.split("::")
                ok = False
                for f in scope:
                    if f not in texts:
                        try:
                            texts[f] = read(f)
                        except (UnicodeDecodeError, OSError):
                            texts[f] = ""
                    if all(re.search(r"\b%s\b" % re.escape(p), texts[f]) for p in parts):
                        ok = True
                        break
                if not ok:
                    problems.append("step %d names `%s`, found in none of %s" % (n, t, ", ".join(paths)))
        if problems:
            self.fail("\n" + "\n".join(problems) + "\n(ARCHITECTURE.md's recipe is out of date)")
        self.assertGreater(checked, 10)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
