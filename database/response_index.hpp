#pragma once
// responses.h5: the one HDF5 file a user opens. It holds no data, only external links
//   /rves/<key> -> shards/rves/<file>:/rves/<key>
//   /jobs/<key> -> shards/jobs/<file>:/jobs/<key>
// (relative targets, resolved by HDF5 against the index file's own directory) and root
// attributes format, schema_version, conventions, n_rves, n_jobs. It is rebuilt whole from the
// catalog under a temporary name and renamed into place. Internal to database/.
#include <filesystem>
#include <map>
#include <string>

namespace polargrain::database {

inline constexpr const char* response_index_format = "polargrain.responses/1";

struct IndexLinks {
  std::map<std::string, std::string> rves;  ///< key -> shard path relative to the directory
  std::map<std::string, std::string> jobs;
  bool operator==(const IndexLinks&) const = default;
};

void write_response_index(const std::filesystem::path& directory, const IndexLinks& links);
/// Reads the links back; throws naming the file when it is not a responses index.
IndexLinks read_response_index(const std::filesystem::path& index_file);

}  // namespace polargrain::database
