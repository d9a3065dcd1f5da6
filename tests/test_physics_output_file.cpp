// The output gate (core/output_file.hpp): every rule, and what a refusal leaves (nothing new,
// nothing changed).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/output_file.hpp"
#include "scratch_dir.hpp"

using namespace rodperc;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return rodperc::testing::scratch_in("output", name); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

OutputRequest req(const fs::path& p, bool force = false, std::vector<std::string> inputs = {}) {
  return OutputRequest{p.string(), "test", "--out", force, std::move(inputs), {}};
}

std::string refusal(const OutputRequest& r) {
  try {
    OutputFile f(r);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool has_temporaries(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(OutputFile, NothingAppearsUnlessCommitted) {
  const fs::path out = scratch("new.txt");
  {
    OutputFile f(req(out));
    f.write("half");
    EXPECT_TRUE(fs::exists(f.path()));
    EXPECT_EQ(f.path().rfind(fs::canonical(out.parent_path()).string() + "/new.txt.tmp-", 0), 0u);
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(has_temporaries(out.parent_path()));
  write_output_text(req(out), "whole\n");
  EXPECT_EQ(slurp(out), "whole\n");
  EXPECT_FALSE(has_temporaries(out.parent_path()));
}

TEST(OutputFile, AnExistingFileOnlyWithForce) {
  const fs::path out = scratch("exists.txt");
  put(out, "mine");
  const std::string m = refusal(req(out));
  EXPECT_NE(m.find("test: --out '" + out.string() + "' exists: pass --force"), std::string::npos)
      << m;
  EXPECT_EQ(slurp(out), "mine");
  write_output_text(req(out, true), "new");
  EXPECT_EQ(slurp(out), "new");
}

TEST(OutputFile, AFileThatAppearsMeanwhileIsNotReplaced) {
  const fs::path out = scratch("race.txt");
  OutputFile f(req(out));
  f.write("late");
  put(out, "first");
  EXPECT_THROW(f.commit(), InputError);
  EXPECT_EQ(slurp(out), "first");
}

TEST(OutputFile, AFileSwappedMeanwhileIsNotReplacedEvenWithForce) {
  const fs::path out = scratch("swap.txt");
  put(out, "a");
  OutputFile f(req(out, true));
  f.write("b");
  fs::remove(out);
  put(out, "c");  // another inode
  EXPECT_THROW(f.commit(), InputError);
  EXPECT_EQ(slurp(out), "c");
}

TEST(OutputFile, NeverALinkNorThroughOne) {
  const fs::path target = scratch("target.txt");
  put(target, "precious");
  const fs::path link = scratch("link.txt");
  fs::create_symlink(target, link);
  for (bool force : {false, true}) {
    const std::string m = refusal(req(link, force));
    EXPECT_NE(m.find("is a symbolic link"), std::string::npos) << m;
  }
  EXPECT_EQ(slurp(target), "precious");
  EXPECT_TRUE(fs::is_symlink(link));
  // A dangling link too (writing would create its target).
  const fs::path dangling = scratch("dangling.txt");
  fs::create_symlink(scratch("nowhere.txt"), dangling);
  EXPECT_NE(refusal(req(dangling, true)).find("symbolic link"), std::string::npos);
  EXPECT_FALSE(fs::exists(scratch("nowhere.txt")));
}

TEST(OutputFile, TheFolderIsResolvedOnce) {
  // `sub/../x` and a linked folder name the canonical file.
  fs::create_directories(scratch("sub"));
  const fs::path out = scratch("sub") / ".." / "via_dotdot.txt";
  OutputFile f(req(out));
  EXPECT_EQ(f.final_path(), fs::canonical(scratch("")).string() + "/via_dotdot.txt");
}

TEST(OutputFile, NeverTheCommandsInputEvenWithForce) {
  const fs::path in = scratch("input.json");
  put(in, "{}");
  const fs::path link = scratch("input_link.json");
  fs::create_symlink(in, link);
  const fs::path hard = scratch("input_hard.json");
  fs::create_hard_link(in, hard);
  // The input named through a link; the output a hard link of it: the same inode.
  const std::string m = refusal(req(hard, true, {link.string()}));
  EXPECT_NE(m.find("is the input"), std::string::npos) << m;
  EXPECT_NE(refusal(req(in, true, {in.string()})).find("is the input"), std::string::npos);
  EXPECT_EQ(slurp(in), "{}");
}

TEST(OutputFile, NeverAnHdf5FileUnderATextOutput) {
  const fs::path h5 = scratch("store.h5");
  put(h5, std::string("\x89HDF\r\n\x1a\n", 8) + "rest");
  const std::string m = refusal(req(h5, true));
  EXPECT_NE(m.find("is an HDF5 file"), std::string::npos) << m;
  // After a user block of 512 bytes as well.
  const fs::path ub = scratch("userblock.h5");
  put(ub, std::string(512, ' ') + std::string("\x89HDF\r\n\x1a\n", 8));
  EXPECT_TRUE(has_hdf5_signature(ub.string()));
  EXPECT_NE(refusal(req(ub, true)).find("is an HDF5 file"), std::string::npos);
  // An HDF5 output asks the store's rule.
  OutputRequest r = req(h5, true);
  r.hdf5_refusal = [](const std::string&) { return std::string("is a campaign store"); };
  EXPECT_NE(refusal(r).find("is a campaign store"), std::string::npos);
  r.hdf5_refusal = [](const std::string&) { return std::string(); };
  EXPECT_EQ(refusal(r), "");
}

TEST(OutputFile, DirectoriesDevicesAndMissingFolders) {
  EXPECT_NE(refusal(req(scratch(""), true)).find("directory"), std::string::npos);
  EXPECT_NE(refusal(req("/dev/null", true)).find("not a regular file"), std::string::npos);
  EXPECT_NE(refusal(req("/dev/stdout", true)).find("/dev/stdout"), std::string::npos);
  EXPECT_NE(refusal(req(scratch("no/such/dir/x.txt"))).find("does not exist"), std::string::npos);
  EXPECT_NE(refusal(req("")).find("empty"), std::string::npos);
}

TEST(OutputFile, LeftoversOfDeadWritersAreRemovedLiveOnesKept) {
  const fs::path out = scratch("left.txt");
  put(fs::path(out.string() + ".tmp-DEADAA"), "x");  // a killed writer's: nobody locks it
  OutputFile live(req(out));                         // removes it, and locks its own
  EXPECT_FALSE(fs::exists(out.string() + ".tmp-DEADAA"));
  OutputFile second(req(out));  // must not remove the live one
  EXPECT_TRUE(fs::exists(live.path()));
  EXPECT_TRUE(fs::exists(second.path()));
}

TEST(OutputFile, TheCommittedFileHasTheUsualPermissions) {
  const fs::path out = scratch("perm.txt");
  const mode_t mask = umask(022);
  write_output_text(req(out), "x");
  umask(mask);
  EXPECT_EQ(fs::status(out).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                fs::perms::others_read);
}
