#include "database/response_index.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <vector>

#include "core/error.hpp"
#include "core/hdf5_file.hpp"
#include "database/database.hpp"
#include "database/durable_file.hpp"

namespace polargrain::database {
namespace {

constexpr const char* index_name = "responses.h5";

void create_links(const std::filesystem::path& file_path, const std::string& group,
                  const std::map<std::string, std::string>& links) {
  // Hdf5File has no external links; the C API call is local to this function.
  const hid_t file = H5Fopen(file_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) throw Error(file_path.string() + ": cannot reopen the new index");
  bool ok = true;
  for (const auto& [key, target] : links) {
    const std::string name = group + "/" + key;
    if (H5Lcreate_external(target.c_str(), name.c_str(), file, name.c_str(), H5P_DEFAULT,
                           H5P_DEFAULT) < 0) {
      ok = false;
      break;
    }
  }
  if (H5Fclose(file) < 0) ok = false;
  if (!ok) throw Error(file_path.string() + ": cannot create the external links under " + group);
}

std::map<std::string, std::string> external_links(hid_t file, const std::filesystem::path& path,
                                                  const std::string& group,
                                                  const std::vector<std::string>& names) {
  std::map<std::string, std::string> links;
  for (const auto& key : names) {
    const std::string name = group + "/" + key;
    H5L_info_t info;
    if (H5Lget_info(file, name.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_EXTERNAL)
      throw Error(path.string() + ": " + name + ": not an external link");
    std::vector<char> buffer(info.u.val_size);
    if (H5Lget_val(file, name.c_str(), buffer.data(), buffer.size(), H5P_DEFAULT) < 0)
      throw Error(path.string() + ": " + name + ": cannot read the link");
    unsigned flags = 0;
    const char* target_file = nullptr;
    const char* target_object = nullptr;
    if (H5Lunpack_elink_val(buffer.data(), buffer.size(), &flags, &target_file, &target_object) < 0 ||
        name != target_object)
      throw Error(path.string() + ": " + name + ": unexpected link target");
    links.emplace(key, target_file);
  }
  return links;
}

}  // namespace

void write_response_index(const std::filesystem::path& directory, const IndexLinks& links) {
  const auto final_path = directory / index_name;
  const auto temporary = directory / (".tmp-" + std::to_string(::getpid()) + "-" + index_name);
  {
    Hdf5File file(temporary, Hdf5File::Mode::create_truncate);
    file.create_group("/rves");
    file.create_group("/jobs");
    file.write_attribute("/", "format", response_index_format);
    file.write_attribute("/", "schema_version", static_cast<double>(schema_version));
    file.write_attribute("/", "conventions", conventions_version);
    file.write_attribute("/", "n_rves", static_cast<double>(links.rves.size()));
    file.write_attribute("/", "n_jobs", static_cast<double>(links.jobs.size()));
  }
  create_links(temporary, "/rves", links.rves);
  create_links(temporary, "/jobs", links.jobs);
  fsync_path(temporary);
  durable_rename(temporary, final_path);
}

IndexLinks read_response_index(const std::filesystem::path& index_file) {
  IndexLinks links;
  std::vector<std::string> rves, jobs;
  {
    const Hdf5File file(index_file, Hdf5File::Mode::read_only);
    if (!file.has_attribute("/", "format") ||
        file.read_string_attribute("/", "format") != response_index_format)
      throw Error(index_file.string() + ": not a " + std::string(response_index_format) + " index");
    rves = file.members("/rves");
    jobs = file.members("/jobs");
  }
  const hid_t file = H5Fopen(index_file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw Error(index_file.string() + ": cannot open as HDF5");
  try {
    links.rves = external_links(file, index_file, "/rves", rves);
    links.jobs = external_links(file, index_file, "/jobs", jobs);
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
  return links;
}

}  // namespace polargrain::database
