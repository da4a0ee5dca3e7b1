#pragma once
// The JSON Schema of a configuration and its resolved form with every default, both taken
// from the reader itself (docs/config.md §6): while a ConfigRecorder is active on the thread,
// every typed read of ConfigNode (core/config.hpp) notes the key, its type, range, choices and
// default. There is no second list of keys to keep in step with the readers.
//
//   config_schema(reader, title)      runs `reader` in probe mode over a seed document: a
//                                     missing key reads as a placeholder inside its range, and
//                                     each choice, optional key and boolean is taken both ways
//                                     over repeated runs until no run finds anything new; the
//                                     notes become a draft 2020-12 schema.
//   config_with_defaults(doc, reader) runs `reader` on a real document and inserts every
//                                     default it fell back to.
// A reader that validates across keys (hole_radius < half_width) or opens files may stop a
// probe run early; the object it stopped in is then left open (additionalProperties not
// false), so that the schema never rejects what the reader accepts.
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.hpp"

namespace polargrain {

/// A reader of one tool's configuration: validates the document (throws polargrain::Error
/// on bad input) and does nothing else of consequence (no outputs, no long computation).
using ConfigReader = std::function<void(const ConfigDocument&)>;

/// The draft 2020-12 JSON Schema of what `reader` reads, titled `title`. The probe starts
/// from `seed` (a small valid config, or {}; an array: several, probed in turn): its values
/// are read as they are, so that a section the reader validates as a whole (a contact law)
/// lets the probe go on; its choices, booleans and the keys it lacks are still taken every way.
nlohmann::json config_schema(const ConfigReader& reader, const std::string& title,
                             const nlohmann::json& seed = nlohmann::json::object());

/// `document.resolved()` with every default `reader` used for an absent key inserted where
/// the key would be. An absent optional section stays absent: its presence can mean
/// something (a sweep, a scaling), so only the defaults of sections the config has are added.
nlohmann::json config_with_defaults(const ConfigDocument& document, const ConfigReader& reader);

/// What ConfigNode notes while a recorder is active (config.cpp calls it; use the two
/// functions above).
class ConfigRecorder {
 public:
  enum class Kind { number, integer, boolean, string, numbers, array, object, any, map };

  explicit ConfigRecorder(bool probing);
  ~ConfigRecorder();
  ConfigRecorder(const ConfigRecorder&) = delete;
  ConfigRecorder& operator=(const ConfigRecorder&) = delete;

  /// The recorder active on this thread, or nullptr.
  static ConfigRecorder* active();
  bool probing() const { return probing_; }
  /// Whether reads of a node of `file` are noted: the document's own nodes and those of the
  /// documents a reader derives from it ("FILE [variant]"), not of other files it loads.
  bool records(const std::string& file) const { return file == document_ || file.starts_with(document_ + " ["); }
  void set_document(std::string file) { document_ = std::move(file); }

  /// A read of `key` of the node at `node` (ConfigNode's dotted path).
  void note(const std::string& node, std::string_view key, Kind kind, const NumberRange* range = nullptr,
            std::span<const std::string_view> choices = {}, std::optional<std::size_t> size = std::nullopt);
  /// `key` of `node` has a default (it is then not required); `used` when the reader fell back to it.
  void note_default(const std::string& node, std::string_view key, const nlohmann::json& fallback, bool used);
  /// The reader asked whether `key` is there: the key is optional.
  void note_optional(const std::string& node, std::string_view key);
  /// as_number()/as_string() of an array element or map value at `node`.
  void note_self(const std::string& node, Kind kind, const NumberRange* range = nullptr);
  /// keys() of `node`: an object keyed by names (boundary names), not by a fixed set.
  void note_map(const std::string& node);
  /// raw_self() of `node`: the object is taken whole (validated elsewhere), any keys allowed.
  void note_verbatim(const std::string& node);
  /// A failure (fail(), fail_here()) reported on the object at `node`.
  void note_failure(const std::string& node);

  /// Probe decisions: one of `alternatives` ways for (node, key), an alternative not yet
  /// taken first; `preferred` is the first tried (a choice's default).
  std::size_t decide(const std::string& node, std::string_view key, std::size_t alternatives,
                     std::size_t preferred = 0);
  /// A placeholder inside `range` (integral when `integral`).
  double placeholder(const NumberRange& range, bool integral);
  /// Keeps `value` alive for the recorder's lifetime (placeholders that nodes point into).
  const nlohmann::json& hold(nlohmann::json value);

  // The probe loop and the results (config_schema.cpp).
  void begin_run(int run);
  /// A new seed: every decision untried again.
  void forget_decisions() { decisions_.clear(); }
  /// Whether the run that just ended noted anything not seen before.
  bool end_run(bool failed);
  /// The most alternatives of any decision so far.
  std::size_t widest_decision() const;
  nlohmann::json schema(const std::string& title) const;
  nlohmann::json with_defaults(const nlohmann::json& document) const;

 private:
  struct Property {
    std::set<Kind> kinds;
    NumberRange range;
    bool integral = false;
    std::optional<nlohmann::json> fallback;
    std::vector<std::string> choices;
    std::optional<std::size_t> size;
    bool optional = false;
    int runs = 0;
    int completed_runs = 0;  ///< runs that read it and ended without an error
    int last_run = -1;
  };
  struct Object {
    std::vector<std::string> order;  ///< keys in the order first read
    std::map<std::string, Property> properties;
    std::set<Kind> self_kinds;
    NumberRange self_range;
    bool map = false;
    bool verbatim = false;
    bool open = false;
    int runs = 0;
    int completed_runs = 0;
    int last_run = -1;
  };
  struct Decision {
    std::size_t alternatives = 0;
    std::set<std::size_t> taken;
  };

  std::size_t take_decision(Decision& d, std::size_t alternatives, std::size_t preferred);
  Object& object_at(const std::string& node);
  Property& property_at(const std::string& node, std::string_view key);
  nlohmann::json object_schema(const std::string& path) const;
  nlohmann::json property_schema(const std::string& path, const Property& p) const;

  bool probing_;
  std::string document_;
  ConfigRecorder* previous_;
  int run_ = 0;
  int placeholders_ = 0;
  bool discovered_ = false;
  std::string last_node_;
  std::map<std::string, Object> objects_;  ///< by path with array indices as "[]"
  std::map<std::string, Decision> decisions_;
  std::map<std::string, std::size_t> run_decisions_;  ///< this run's answers
  std::vector<std::unique_ptr<nlohmann::json>> held_;
  /// Defaults used, by the real dotted path of their node (dump mode).
  std::vector<std::pair<std::string, std::pair<std::string, nlohmann::json>>> used_defaults_;
};

}  // namespace polargrain
