#pragma once
// The one gate every file rodperc writes goes through (stores, beds, pore files, manifests,
// CSV, VTK). The rules, in the order they are checked (docs/errors.md, "Output files"):
//
// - the path is resolved once: its directory made canonical (realpath), its last component
//   never followed: an output that is a symbolic link is refused, so nothing is written
//   through a link (onto the file it points to) or over one;
// - a directory, a device, a pipe or a socket is refused;
// - a file the command reads (`inputs`, compared by device and inode, so a link or a `..`
//   path to it is the same file) is never replaced, not even with --force;
// - an existing HDF5 file (a rodperc store of any format version, a bed, a foreign file) is
//   never replaced by a non-HDF5 output; an HDF5 output asks `hdf5_refusal` (the store layer's
//   rule: never a campaign store) whether it may be, with --force;
// - any other existing file is replaced only with --force.
//
// The content goes to `<name>.tmp-XXXXXX` in the same directory; commit() renames it into
// place (without --force, a rename that cannot replace: a file that appeared meanwhile is not
// overwritten). Destroying an uncommitted OutputFile removes the temporary file. A killed
// process cannot clean up: its temporary file is removed by the next OutputFile of the same
// name (each live one holds a lock on its temporary file; a dead one's is free).
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace rodperc {

struct OutputRequest {
  std::string path;                 // as the user gave it
  std::string command;              // "plan", for the messages
  std::string flag;                 // "--manifest", for the messages
  bool force = false;               // the command's --force
  std::vector<std::string> inputs;  // files the command reads (missing ones are ignored)
  // For HDF5 outputs: "" when the existing HDF5 file at the canonical path may be replaced
  // with --force, otherwise the reason it never may. Empty function: a text output, which
  // never replaces an HDF5 file.
  std::function<std::string(const std::string& canonical_path)> hdf5_refusal;
};

class OutputFile {
 public:
  // InputError (exit 2) naming the file, the flag and the rule when a rule refuses.
  explicit OutputFile(OutputRequest request);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return tmp_; }          // write here
  const std::string& final_path() const { return final_; }  // canonical
  int fd() const { return fd_; }
  bool replaces_existing() const { return existing_; }
  // Writes `text` to the temporary file (RuntimeFailure on a short write, e.g. a full disk).
  void write(std::string_view text);
  // fsync, then rename into place and fsync the directory. RuntimeFailure when the rename
  // fails; InputError when, without --force, a file appeared at the path meanwhile, or the
  // file checked at construction was swapped for another.
  void commit();

 private:
  OutputRequest req_;
  std::string dir_, name_, final_, tmp_;
  int fd_ = -1;
  bool existing_ = false;
  // The existing file checked at construction (the change time tells a new file that got the
  // freed inode number).
  unsigned long long dev_ = 0, ino_ = 0;
  long long ctime_ns_ = 0;
  bool done_ = false;
};

// The path a store or an output is known by: realpath when it exists (links followed, `..`
// resolved), else the canonical directory and the last component. InputError when the
// directory does not exist.
std::string canonical_path(const std::string& path);

// True when the file at `path` starts with the HDF5 signature (at offset 0 or a user block of
// 512 * 2^k bytes).
bool has_hdf5_signature(const std::string& path);

// One call for a whole text output.
void write_output_text(const OutputRequest& request, std::string_view text);

}  // namespace rodperc
