"""ARCHITECTURE.md kept true by the code.

1. The table "Folders and what each may use": every `#include` in src/<folder>/ names the
   folder's own headers, a folder of its "may use" column or a library named there; each folder
   named there comes in a row above (the one-way data flow: nothing includes a layer further
   up); and, the other way, every folder and library named is included somewhere in the folder,
   so the table never claims a dependency that is gone. `everything above` (cli) may use every
   row above it and its libraries.
2. The recipes, every `## How to add ...` section (check_recipes): every path in backquotes
   exists (a glob, or a `<name>` standing for any name, matches a file), every `/dataset` is in
   docs/store_layout.md, every `--option` is defined in src/, and every identifier (or word of a
   code token) occurs, as a word, in src/ or a file of the paths its paragraph names; in the
   observable and sweep-parameter recipes, in a file of the paths named in its own step.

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
CODE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:<[^>]*>[A-Za-z0-9_]*)*(?:::[A-Za-z_][A-Za-z0-9_]*)*")
RECIPE = "How to add"
# The recipes whose identifiers must occur in a file of the paths named in their own step (the
# others: in src/ or in the paths of their paragraph).
STRICT_RECIPES = ("How to add an observable", "How to add a sweep parameter")
# Words of a code token (a signature, an expression) that are the language's, not the code's.
CPP_WORDS = set("""alignas auto bool char const constexpr double else enum false float for if
inline int int32_t int64_t long noexcept nullptr override return short signed size_t static std
string struct template true typename uint32_t uint64_t uint8_t unsigned vector void""".split())


def recipe_sections(doc):
    """[(title, text)] of every `## How to add ...` section, fenced code blocks left out."""
    out = []
    for m in re.finditer(r"^## (%s[^\n]*)\n(.*?)(?=^## |\Z)" % re.escape(RECIPE), doc, re.M | re.S):
        out.append((m.group(1).strip(), re.sub(r"^```.*?^```", "", m.group(2), flags=re.M | re.S)))
    return out


def chunks(text):
    """[(label, text)]: the numbered steps of a recipe (what comes before step 1 is its
    introduction), or its paragraphs when it has no numbered list."""
    steps = re.split(r"^\d+\.\s", text, flags=re.M)
    if len(steps) > 1:
        return [("introduction" if k == 0 else "step %d" % k, c) for k, c in enumerate(steps) if c.strip()]
    paragraphs = [c for c in re.split(r"\n\s*\n", text) if c.strip()]
    return [("paragraph %d" % k, c) for k, c in enumerate(paragraphs, 1)]


def is_path(tok):
    return "/" in tok and not tok.startswith(("/", "-")) and " " not in tok


def glob_of(tok):
    """A path with `<name>` parts (`src/cli/cmd_<name>.cpp`: any name there) as a glob."""
    return re.sub(r"<[^>]*>", "*", tok)


def files_of(tok, root=None):
    """The files a path token names (a folder: every file under it; a glob or a `<name>` part: its
    matches)."""
    root = root or SRC
    pattern = glob_of(tok)
    full = os.path.join(root, pattern)
    if any(ch in pattern for ch in "*?["):
        out = []
        for p in glob.glob(full):
            out += files_of(os.path.relpath(p, root), root) if os.path.isdir(p) else [p]
        return sorted(out)
    if os.path.isdir(full):
        out = []
        for base, _, files in os.walk(full):
            out += [os.path.join(base, f) for f in files if not f.endswith((".pyc",))]
        return sorted(out)
    return [full] if os.path.isfile(full) else []


def word_pattern(word):
    """A word of the code, its `<name>` parts (`cmd_<name>`) matching any identifier part."""
    parts = re.split(r"<[^>]*>", word)
    return r"(?<![A-Za-z0-9_])%s(?![A-Za-z0-9_])" % r"[A-Za-z0-9_]+".join(re.escape(p) for p in parts)


class Texts:
    """File contents read once."""

    def __init__(self):
        self.cache = {}

    def __call__(self, path):
        if path not in self.cache:
            try:
                self.cache[path] = read(path)
            except (UnicodeDecodeError, OSError):
                self.cache[path] = ""
        return self.cache[path]


def check_recipes(doc, root=None, layout=None, strict=STRICT_RECIPES):
    """Problems with the `## How to add` sections of `doc` and the number of tokens checked.

    Every backquoted token is checked: a path exists (a folder, a file or a glob's match:
    `<name>` parts match any name); a `/dataset` is in docs/store_layout.md; an `--option`
    is a quoted string of src/; an identifier (`Name`, `Class::member`: every part in one file)
    occurs as a word in a file of the paths of its step (strict recipes) or, for the others, in
    such a file or anywhere in src/; a code token (a signature, an expression) has each of its
    own words found as an identifier is. A token none of these can check is a problem too."""
    root = root or SRC
    if layout is None:
        layout = read(os.path.join(root, "docs", "store_layout.md"))
    texts = Texts()
    src_files = files_of("src", root)
    problems, checked = [], 0
    for title, text in recipe_sections(doc):
        for label, chunk in chunks(text):
            where = "'%s', %s" % (title, label)
            toks = re.findall(r"`([^`\n]+)`", chunk)
            scope, paths = [], []
            for t in toks:
                if is_path(t):
                    checked += 1
                    paths.append(t)
                    f = files_of(t, root)
                    if not f:
                        problems.append("%s names `%s`, which does not exist" % (where, t))
                    scope += f
            wide = scope if title in strict else scope + src_files

            def found(word):
                parts = word.split("::")
                return any(all(re.search(word_pattern(p), texts(f)) for p in parts) for f in wide)

            for t in toks:
                if is_path(t):
                    continue
                checked += 1
                if t.startswith("/"):
                    base = re.sub(r"<[^>]*>.*$", "", t).rstrip("/")
                    if "`%s" % base not in layout:
                        problems.append("%s names the dataset `%s`, not in docs/store_layout.md" % (where, t))
                    continue
                if t.startswith("--"):
                    opt = t.split()[0].split("=")[0]
                    if not any('"%s"' % opt in texts(f) for f in src_files):
                        problems.append("%s names the option `%s`, which no file of src/ defines" % (where, opt))
                    continue
                if title in strict and not scope:
                    problems.append("%s names `%s` but no path to find it in" % (where, t))
                    continue
                searched = ", ".join(paths) if title in strict else ", ".join(["src/"] + paths)
                if IDENT.match(re.sub(r"<[^>]*>", "x", t)):
                    if not found(t):
                        problems.append("%s names `%s`, found in none of %s" % (where, t, searched))
                    continue
                # A code token: its words, `<name>` parts kept inside a word, template
                # arguments (`<std::string>`) dropped.
                code = re.sub(r"<(?![A-Za-z_]+>)[^>]*>", " ", t)
                words = [w for w in re.findall(CODE_WORD, code) if w not in CPP_WORDS]
                if not words:
                    problems.append("%s: `%s` is neither a path, a /dataset, an option nor code the test can "
                                    "check" % (where, t))
                    continue
                missing = [w for w in words if w.split("::")[-1] not in CPP_WORDS and not found(w)]
                if missing:
                    problems.append("%s: `%s` names %s, found in none of %s" % (
                        where, t, ", ".join(missing), searched))
    return problems, checked


class RecipeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.doc = read(os.path.join(SRC, "ARCHITECTURE.md"))

    def test_the_recipes_exist(self):
        titles = [t for t, _ in recipe_sections(self.doc)]
        for t in STRICT_RECIPES + ("How to add a contact law",):
            self.assertIn(t, titles)
        for t in STRICT_RECIPES:
            steps = [c for c in re.split(r"^\d+\.\s", section(self.doc, t), flags=re.M)[1:]]
            self.assertGreaterEqual(len(steps), 3, "the recipe '%s' has fewer than 3 numbered steps" % t)

    def test_every_path_and_name_of_the_recipes_exists(self):
        problems, checked = check_recipes(self.doc)
        if problems:
            self.fail("\n" + "\n".join(problems) + "\n(ARCHITECTURE.md's recipes are out of date)")
        self.assertGreater(checked, 40)

    def test_the_checker_fails_on_a_missing_file_or_name(self):
        # A recipe naming what does not exist must fail, in a strict recipe and in any other.
        good = "## How to add a thing\n\nEdit `src/store/schema.cpp` (`result_fields`, `RP_ROD`).\n"
        self.assertEqual(check_recipes(good)[0], [])
        cases = {
            "`src/store/no_such_file.cpp`": "does not exist",
            "`NoSuchSymbolAnywhereInSrc`": "found in none",
            "`StoreFile::no_such_member_anywhere`": "found in none",
            "`double no_such_function_anywhere(int x) const`": "no_such_function_anywhere",
            "`--no-such-option-anywhere`": "no file of src/ defines",
            "`/no_such_dataset_anywhere`": "not in docs/store_layout.md",
            "`src/cli/cmd_<name>.hpp`": "does not exist",
        }
        for tok, why in cases.items():
            for title in ("How to add a thing", STRICT_RECIPES[0]):
                doc = "## %s\n\n1. In `src/store/schema.cpp`: %s.\n" % (title, tok)
                problems = check_recipes(doc)[0]
                self.assertTrue(problems and why in problems[0], "%s in '%s': %s" % (tok, title, problems))
        # In a strict recipe a name must be in its step's paths, not merely somewhere in src/.
        doc = "## %s\n\n1. In `src/store/schema.cpp`: `RodIntegrator`.\n" % STRICT_RECIPES[0]
        self.assertTrue(check_recipes(doc)[0])
        doc = "## How to add a thing\n\n1. In `src/store/schema.cpp`: `RodIntegrator`.\n"
        self.assertEqual(check_recipes(doc)[0], [])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
