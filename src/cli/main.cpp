// rodperc: rigid rods percolating through a frozen bed of spheres (docs in README.md).
// Exit codes: 0 success, 1 runtime failure, 2 bad input or usage.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/mpi_session.hpp"
#include "core/error.hpp"
#include "core/version.hpp"

namespace {

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

void top_help(std::FILE* out) {
  std::fprintf(
      out,
      "usage: rodperc COMMAND [options]   (rodperc COMMAND --help for a command's options)\n\n");
  std::fprintf(
      out,
      "Rigid rods falling through a frozen bed of spheres (DEM), one task or whole campaigns.\n\n");
  std::fprintf(out, "commands:\n");
  for (const auto& c : rodperc::cli::commands())
    std::fprintf(out, "  %-10s %s\n", c.name, c.summary);
  std::fprintf(out, "\nexit codes: 0 success, 1 runtime failure, 2 bad input or usage\n");
  std::fprintf(out, "version: %s\n", rodperc::kCodeVersion);
}

int fail(int code, const std::string& msg) {
  std::fprintf(stderr, "rodperc: %s\n", one_line(msg).c_str());
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rodperc;
  // Past `ulimit -f` a write fails with EFBIG instead of killing the process (SIGXFSZ), so the
  // error paths run: one line, exit 1, temporary files removed.
  std::signal(SIGXFSZ, SIG_IGN);
  if (argc < 2) {
    top_help(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    if (name == "help" && argc > 2) {
      if (const auto* c = cli::find_command(argv[2])) return c->run({"--help"});
      return fail(2, "unknown command '" + std::string(argv[2]) + "' (see rodperc --help)");
    }
    top_help(stdout);
    return 0;
  }
  if (name == "--version") {
    std::printf("rodperc %s (store format %d)\n", kCodeVersion, kStoreFormatVersion);
    return 0;
  }
  const cli::Command* cmd = cli::find_command(name);
  if (!cmd) return fail(2, "unknown command '" + name + "' (see rodperc --help)");
  std::vector<std::string> args(argv + 2, argv + argc);
  std::unique_ptr<cli::MpiSession> mpi;
  int code = 0;
  try {
    if (cmd->before_mpi) cmd->before_mpi();
    if (cmd->needs_mpi) mpi = std::make_unique<cli::MpiSession>(&argc, &argv);
    code = cmd->run(args);
  } catch (const InputError& e) {
    code = fail(2, e.what());
  } catch (const std::exception& e) {
    code = fail(1, e.what());
  } catch (...) {
    code = fail(1, "unknown error");
  }
  // Every file has been closed by its owner by now (RAII, on every path). HDF5's exit handler
  // would walk its identifiers again, and after a failed close on a full disk it crashes in
  // H5F__close_cb / H5D_close: end here, after MPI_Finalize and with stdio flushed.
  mpi.reset();
  std::fflush(nullptr);
  std::_Exit(code);
}
