// Standalone bed files (bed_file.hpp): one bed in the group layout of a store's beds.
#include "store/bed_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "bed/bed_check.hpp"
#include "bed/bed_stats.hpp"
#include "bed/bed_text_io.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "store/bed_group.hpp"
#include "store/h5.hpp"
#include "store/hdf5_output.hpp"

namespace rodperc::store {

using h5::Hid;

namespace {
constexpr const char* kBedFormat = "rodperc-bed";

struct OpenBeds {
  Hid file, beds;
  std::string id;
};

OpenBeds open_beds(const std::string& path, const std::string& bed_id) {
  h5::init();
  {
    FILE* fp = std::fopen(path.c_str(), "rb");
    if (!fp) throw RuntimeFailure("cannot open bed file '" + path + "': " + std::strerror(errno));
    std::fclose(fp);
  }
  if (!h5::is_hdf5_file(path)) throw InputError("'" + path + "' is not an HDF5 file");
  OpenBeds o;
  Hid fapl = h5::file_access(false, MPI_COMM_SELF, path);
  o.file = Hid(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl));
  if (!o.file.valid()) h5::fail("opening", path);
  // Any other HDF5 file, whatever its `format` attribute holds (a number, an array, text in
  // a type HDF5 cannot convert), is simply not a bed.
  std::string fmt;
  try {
    if (h5::has_attr(o.file, "format")) fmt = h5::attr_string(o.file, "format", path);
  } catch (const std::exception&) {
    fmt = "(not a string)";
  }
  if (fmt != kBedFormat && fmt != kStoreFormat)
    throw InputError("'" + path + "' is not a rodperc bed or store" +
                     (fmt.empty() ? "" : " (its format attribute is '" + fmt + "')"));
  // The /beds part is unchanged since format 2 (3 added /trace to stores): beds of version 2
  // files still load.
  constexpr std::int64_t kOldestBedVersion = 2;
  const std::int64_t ver = h5::attr_int(o.file, "format_version", path);
  if (ver < kOldestBedVersion || ver > kStoreFormatVersion)
    throw InputError("'" + path + "' has format version " + std::to_string(ver) +
                     "; this rodperc reads beds of " + std::to_string(kOldestBedVersion) + " to " +
                     std::to_string(kStoreFormatVersion));
  o.beds = h5::open_group(o.file, "beds", path);
  const auto ids = h5::read_strings(o.beds, "ids", path);
  if (!bed_id.empty()) {
    if (std::find(ids.begin(), ids.end(), bed_id) == ids.end())
      throw InputError("'" + path + "' has no bed '" + bed_id + "'");
    o.id = bed_id;
  } else if (ids.size() == 1) {
    o.id = ids[0];
  } else {
    std::string list;
    for (const auto& i : ids) list += (list.empty() ? "" : ", ") + i;
    throw InputError("'" + path + "' holds " + std::to_string(ids.size()) + " beds (" + list +
                     "): choose one by its id");
  }
  return o;
}

void close_file(Hid& f, const std::string& path) {
  if (!f.valid()) return;
  h5::check_status(H5Fclose(f.release()), "closing", path);
}
}  // namespace

void write_bed_h5(const Bed& bed, const std::string& path, const Material* material) {
  write_bed_h5(bed, OutputRequest{path, "write_bed_h5", "", true, {}, {}}, material);
}

void write_bed_h5(const Bed& bed, const OutputRequest& out, const Material* material,
                  const std::function<void(const std::string& tmp_path)>& before_commit) {
  h5::init();
  const std::string& path = out.path;
  const BedSlot slot = bed_slot(bed);
  const BedStats stats = compute_bed_stats(bed, slot.stats_r_max_d_L, slot.stats_bins);
  Hdf5Output tmp(out);
  {
    Hid fapl = h5::file_access(false, MPI_COMM_SELF, tmp.path());
    Hid f(H5Fcreate(tmp.path().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
    if (!f.valid()) h5::fail("creating", path);
    const std::string& F = path;
    h5::attr(f, "format", kBedFormat, F);
    h5::attr(f, "format_version", kStoreFormatVersion, F);
    h5::attr(f, "code_version", kCodeVersion, F);
    h5::attr(f, "layout_doc", "docs/store_layout.md of rodperc (section Beds)", F);
    if (material) detail::write_material_attrs(f, *material, F);
    {
      Hid beds = h5::create_group(f, "beds", F);
      Hid st = h5::string_type(kIdWidth);
      Hid ids =
          h5::create_dataset(beds, "ids", st, {1}, "", "bed ids; bed b lives in /beds/<ids[b]>", F);
      auto buf = h5::pack_strings({slot.id}, kIdWidth, "bed id");
      h5::write_whole(ids, st, buf.data(), F);
      detail::create_bed_group(beds, slot, F);
      detail::write_bed_group(beds, slot, bed, stats, F);
    }
    close_file(f, path);
  }
  if (before_commit) before_commit(tmp.path());
  tmp.commit();
}

Bed read_bed_h5(const std::string& path, const std::string& bed_id) {
  OpenBeds o = open_beds(path, bed_id);
  Bed b = detail::read_bed_group(o.beds, o.id, path);
  o.beds.reset();
  close_file(o.file, path);
  return b;
}

BedStats read_bed_stats_h5(const std::string& path, const std::string& bed_id) {
  OpenBeds o = open_beds(path, bed_id);
  BedStats s = detail::read_bed_stats_group(o.beds, o.id, path);
  o.beds.reset();
  close_file(o.file, path);
  return s;
}

Bed load_bed_file(const std::string& path, const std::string& bed_id, const BedCheck& check) {
  {
    // Missing or a directory: bad input (exit 2); there but unreadable: a failure (exit 1).
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError("bed '" + path + "' does not exist");
    if (std::filesystem::is_directory(path, ec))
      throw InputError("bed '" + path + "' is a directory, not a bed file");
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw RuntimeFailure("cannot read bed '" + path + "': " + std::strerror(errno));
  }
  if (h5::is_hdf5_file(path)) {
    // A bed file is as foreign as a text bed: any tool can write one.
    Bed bed = read_bed_h5(path, bed_id);
    check_bed(bed, BedSource{path, {}}, check);
    return bed;
  }
  if (!bed_id.empty())
    throw InputError("--bed-id applies to HDF5 files; '" + path + "' is a text bed");
  return read_bed_text(path, check);
}

}  // namespace rodperc::store
