#include "core/config.hpp"

#include <cmath>
#include <spdlog/fmt/fmt.h>

#include "core/config_schema.hpp"
#include "core/config_sweep.hpp"
#include "core/error.hpp"
#include "core/input_file.hpp"

namespace polargrain {
namespace {

// A key as paths show it: control bytes (a NUL would end the message where it is printed)
// and the backslash are escaped, so that distinct keys keep distinct paths.
std::string printable_key(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (const char c : key) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) out += fmt::format("\\u{:04x}", byte);
    else if (c == '\\') out += "\\\\";
    else out += c;
  }
  return out;
}

std::string join_path(const std::string& parent, std::string_view key) {
  if (!key.empty() && key.front() == '[') return parent + std::string(key);  // an index, "[3]"
  if (parent.empty()) return printable_key(key);
  return parent + "." + printable_key(key);
}

std::string format_number(double v) { return fmt::format("{:.12g}", v); }

/// A JSON value as echoed in a message: its text, cut to a short excerpt.
std::string echo(const nlohmann::json& v) { return excerpt(v.dump()); }

// nlohmann's parser is iterative, but much of what follows a parse (dump, copies, the
// unread-key walk) recurses; a document deeper than this is refused while it is parsed.
// Duplicate keys are refused there too: nlohmann keeps the last silently.
class ParseGuard {
 public:
  explicit ParseGuard(std::string name) : name_(std::move(name)) {}

  bool operator()(int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (frames_.size() >= max_config_depth)
          throw Error(name_ + ": invalid JSON: nested deeper than " + std::to_string(max_config_depth) + " levels at " +
                      excerpt(path(), 80));
        frames_.push_back({event == Event::object_start, {}, {}, 0});
        break;
      case Event::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second)
          throw Error(name_ + ": " + excerpt(path(), 80) + ": duplicate key in a JSON object");
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        count_element();
        break;
      case Event::value: count_element(); break;
    }
    return true;
  }

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;    ///< current key of an object
    std::size_t index;  ///< current element of an array
  };
  void count_element() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
  }
  // Dotted path of the value being read ("(top level)" for the root).
  std::string path() const {
    std::string out;
    for (const Frame& f : frames_) out = f.object ? join_path(out, f.key) : out + "[" + std::to_string(f.index) + "]";
    return out.empty() ? "(top level)" : out;
  }

  std::string name_;
  std::vector<Frame> frames_;
};

/// Parses JSON text under the depth and duplicate-key rules; nlohmann's own parse errors
/// propagate as nlohmann::json::parse_error.
nlohmann::json parse_guarded(std::string_view text, const std::string& name) {
  return nlohmann::json::parse(text, ParseGuard(name));
}

// The first key of `v` (depth first, in document order) that was not read.
std::optional<std::string> first_unread(const nlohmann::json& v, const std::string& path, const ConfigState& log) {
  if (!path.empty() && log.read.count(path + "#whole")) return std::nullopt;
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string child = join_path(path, it.key());
      if (!log.read.count(child)) return child;
      if (auto inner = first_unread(it.value(), child, log)) return inner;
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string child = path + "[" + std::to_string(i) + "]";
      if (auto inner = first_unread(v[i], child, log)) return inner;
    }
  }
  return std::nullopt;
}

// The recorder of config_schema.hpp, when one is active on this thread: every typed read
// below notes itself, and in probe mode a missing key reads as a placeholder.
using RecordedKind = ConfigRecorder::Kind;
ConfigRecorder* active_recorder(const std::string& file) {
  ConfigRecorder* r = ConfigRecorder::active();
  return r != nullptr && r->records(file) ? r : nullptr;
}
ConfigRecorder* probe_recorder(const std::string& file) {
  ConfigRecorder* r = active_recorder(file);
  return r != nullptr && r->probing() ? r : nullptr;
}

}  // namespace

std::string excerpt(std::string_view text, std::size_t limit) {
  if (text.size() <= limit) return std::string(text);
  std::size_t cut = limit > 3 ? limit - 3 : 0;                                      // room for the 3-byte "…"
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // not inside a UTF-8 character
  return std::string(text.substr(0, cut)) + "…";
}

ConfigNode::ConfigNode(const nlohmann::json* value, std::string file, std::string pointer,
                       std::shared_ptr<ConfigState> log)
    : value_(value), file_(std::move(file)), pointer_(std::move(pointer)), log_(std::move(log)) {}

std::string ConfigNode::path_of(std::string_view key) const { return join_path(pointer_, key); }

void ConfigNode::fail(std::string_view key, const std::string& message) const {
  if (ConfigRecorder* r = probe_recorder(file_)) r->note_failure(pointer_);
  throw Error(file_ + ": " + path_of(key) + ": " + message);
}

void ConfigNode::fail_here(const std::string& message) const {
  if (ConfigRecorder* r = probe_recorder(file_)) r->note_failure(pointer_);
  throw Error(file_ + ": " + (pointer_.empty() ? std::string("(top level)") : pointer_) + ": " + message);
}

const nlohmann::json* ConfigNode::find(std::string_view key) const {
  if (value_->is_null() && probe_recorder(file_) != nullptr) return nullptr;  // a probe's array element
  if (!value_->is_object()) fail_here("must be an object, got " + type_name(*value_));
  auto it = value_->find(std::string(key));
  return it == value_->end() ? nullptr : &*it;
}

const nlohmann::json& ConfigNode::required(std::string_view key) const {
  const nlohmann::json* v = find(key);
  if (v == nullptr) fail(key, "required key is missing");
  return *v;
}

void ConfigNode::mark_read(std::string_view key, bool with_contents) const {
  log_->read.insert(path_of(key));
  if (with_contents) log_->read.insert(path_of(key) + "#whole");
}

bool ConfigNode::has(std::string_view key) const {
  const bool present = find(key) != nullptr;
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note_optional(pointer_, key);
    if (!present && r->probing()) return r->decide(pointer_, key, 2) == 1;
  }
  return present;
}

ConfigNode ConfigNode::child(std::string_view key) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::object);
    if (r->probing() && find(key) == nullptr) {
      mark_read(key, false);
      return ConfigNode(&r->hold(nlohmann::json::object()), file_, path_of(key), log_);
    }
  }
  const nlohmann::json& v = required(key);
  mark_read(key, false);
  if (!v.is_object()) fail(key, "must be an object, got " + type_name(v));
  return ConfigNode(&v, file_, path_of(key), log_);
}

std::optional<ConfigNode> ConfigNode::optional_child(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

double ConfigNode::checked_number(const nlohmann::json& v, const std::string& path, const NumberRange& range) const {
  auto error = [&](const std::string& m) { throw Error(file_ + ": " + path + ": " + m); };
  if (!v.is_number()) error("must be a number, got " + type_name(v) + " " + echo(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) error("must be finite, got " + format_number(x));
  if (range.greater_than && !(x > *range.greater_than))
    error("must be > " + format_number(*range.greater_than) + ", got " + format_number(x));
  if (range.at_least && !(x >= *range.at_least))
    error("must be >= " + format_number(*range.at_least) + ", got " + format_number(x));
  if (range.less_than && !(x < *range.less_than))
    error("must be < " + format_number(*range.less_than) + ", got " + format_number(x));
  if (range.at_most && !(x <= *range.at_most))
    error("must be <= " + format_number(*range.at_most) + ", got " + format_number(x));
  return x;
}

double ConfigNode::number(std::string_view key, const NumberRange& range) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::number, &range);
    if (r->probing() && find(key) == nullptr) return r->placeholder(range, false);
  }
  const nlohmann::json& v = required(key);
  mark_read(key, false);
  return checked_number(v, path_of(key), range);
}

double ConfigNode::number_or(std::string_view key, double fallback, const NumberRange& range) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    const bool absent = find(key) == nullptr;
    r->note_default(pointer_, key, fallback, absent);
    if (absent) {
      r->note(pointer_, key, RecordedKind::number, &range);
      return fallback;
    }
  }
  return has(key) ? number(key, range) : fallback;
}

long long ConfigNode::integer(std::string_view key, const NumberRange& range) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::integer, &range);
    if (r->probing() && find(key) == nullptr) return static_cast<long long>(r->placeholder(range, true));
  }
  const double x = number(key, range);
  if (std::floor(x) != x || std::abs(x) > 9.0e15) fail(key, "must be an integer, got " + format_number(x));
  return static_cast<long long>(x);
}

long long ConfigNode::integer_or(std::string_view key, long long fallback, const NumberRange& range) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    const bool absent = find(key) == nullptr;
    r->note_default(pointer_, key, fallback, absent);
    if (absent) {
      r->note(pointer_, key, RecordedKind::integer, &range);
      return fallback;
    }
  }
  return has(key) ? integer(key, range) : fallback;
}

bool ConfigNode::boolean(std::string_view key) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::boolean);
    if (r->probing()) {
      const nlohmann::json* given = find(key);
      if (given == nullptr) return r->decide(pointer_, key, 2) == 1;
      if (given->is_boolean()) return r->decide(pointer_, key, 2, given->get<bool>() ? 1 : 0) == 1;
    }
  }
  const nlohmann::json& v = required(key);
  mark_read(key, false);
  if (!v.is_boolean()) fail(key, "must be true or false, got " + type_name(v) + " " + echo(v));
  return v.get<bool>();
}

bool ConfigNode::boolean_or(std::string_view key, bool fallback) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    const bool absent = find(key) == nullptr;
    r->note_default(pointer_, key, fallback, absent);
    if (absent) {
      r->note(pointer_, key, RecordedKind::boolean);
      return r->probing() ? r->decide(pointer_, key, 2, fallback ? 1 : 0) == 1 : fallback;
    }
  }
  return has(key) ? boolean(key) : fallback;
}

std::string ConfigNode::string(std::string_view key) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::string);
    if (r->probing() && find(key) == nullptr) return "probe";
  }
  const nlohmann::json& v = required(key);
  mark_read(key, false);
  if (!v.is_string()) fail(key, "must be a string, got " + type_name(v) + " " + echo(v));
  return v.get<std::string>();
}

std::string ConfigNode::string_or(std::string_view key, std::string fallback) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    const bool absent = find(key) == nullptr;
    r->note_default(pointer_, key, fallback, absent);
    if (absent) {
      r->note(pointer_, key, RecordedKind::string);
      return fallback;
    }
  }
  return has(key) ? string(key) : fallback;
}

std::string ConfigNode::choice(std::string_view key, std::span<const std::string_view> choices) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::string, nullptr, choices);
    if (r->probing() && !choices.empty()) {
      // A seed's value is the first alternative tried, the others follow.
      const nlohmann::json* given = find(key);
      std::size_t preferred = 0;
      for (std::size_t i = 0; i < choices.size(); ++i)
        if (given != nullptr && given->is_string() && given->get<std::string>() == choices[i]) preferred = i;
      return std::string(choices[r->decide(pointer_, key, choices.size(), preferred)]);
    }
  }
  const std::string s = string(key);
  std::string listed;
  for (std::string_view c : choices) {
    if (s == c) return s;
    listed += (listed.empty() ? "" : ", ") + std::string(c);
  }
  fail(key, "unknown value " + echo(s) + " (expected one of: " + listed + ")");
}

std::string ConfigNode::choice_or(std::string_view key, std::string fallback,
                                  std::span<const std::string_view> choices) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    const bool absent = find(key) == nullptr;
    r->note_default(pointer_, key, fallback, absent);
    if (absent) {
      r->note(pointer_, key, RecordedKind::string, nullptr, choices);
      if (!r->probing() || choices.empty()) return fallback;
      std::size_t preferred = 0;
      for (std::size_t i = 0; i < choices.size(); ++i)
        if (choices[i] == fallback) preferred = i;
      return std::string(choices[r->decide(pointer_, key, choices.size(), preferred)]);
    }
  }
  return has(key) ? choice(key, choices) : fallback;
}

std::vector<double> ConfigNode::numbers(std::string_view key, std::optional<std::size_t> size,
                                        const NumberRange& range) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::numbers, &range, {}, size);
    if (r->probing() && find(key) == nullptr) {
      std::vector<double> out(size.value_or(1));
      for (double& x : out) x = r->placeholder(range, false);
      return out;
    }
  }
  const nlohmann::json& v = required(key);
  mark_read(key, true);
  if (!v.is_array()) fail(key, "must be an array of numbers, got " + type_name(v));
  if (size && v.size() != *size)
    fail(key, "must have " + std::to_string(*size) + " entries, got " + std::to_string(v.size()));
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out.push_back(checked_number(v[i], path_of(key) + "[" + std::to_string(i) + "]", range));
  return out;
}

std::vector<ConfigNode> ConfigNode::array(std::string_view key) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::array);
    if (r->probing() && find(key) == nullptr) {
      mark_read(key, false);
      return {ConfigNode(&r->hold(nullptr), file_, path_of(key) + "[0]", log_)};
    }
  }
  const nlohmann::json& v = required(key);
  mark_read(key, false);
  if (!v.is_array()) fail(key, "must be an array, got " + type_name(v));
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    out.emplace_back(&v[i], file_, path_of(key) + "[" + std::to_string(i) + "]", log_);
  return out;
}

const nlohmann::json& ConfigNode::raw(std::string_view key) const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note(pointer_, key, RecordedKind::any);
    if (r->probing() && find(key) == nullptr) {
      mark_read(key, true);
      return r->hold(nlohmann::json::object());
    }
  }
  const nlohmann::json& v = required(key);
  mark_read(key, true);
  return v;
}

const nlohmann::json& ConfigNode::raw_self() const {
  if (ConfigRecorder* r = active_recorder(file_)) r->note_verbatim(pointer_);
  log_->read.insert(pointer_ + "#whole");
  return *value_;
}

std::vector<std::string> ConfigNode::keys() const {
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note_map(pointer_);
    if (r->probing() && value_->is_null()) return {};
  }
  if (!value_->is_object()) fail_here("must be an object, got " + type_name(*value_));
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) out.push_back(it.key());
  return out;
}

double ConfigNode::as_number(const NumberRange& range) const {
  log_->read.insert(pointer_);
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note_self(pointer_, RecordedKind::number, &range);
    if (r->probing() && value_->is_null()) return r->placeholder(range, false);
  }
  return checked_number(*value_, pointer_, range);
}

std::string ConfigNode::as_string() const {
  log_->read.insert(pointer_);
  if (ConfigRecorder* r = active_recorder(file_)) {
    r->note_self(pointer_, RecordedKind::string);
    if (r->probing() && value_->is_null()) return "probe";
  }
  if (!value_->is_string()) fail_here("must be a string, got " + type_name(*value_));
  return value_->get<std::string>();
}

void ConfigNode::require_all_read() const {
  if (probe_recorder(file_) != nullptr) return;  // a probe's seed keeps the keys of the branches not taken
  if (auto key = first_unread(*value_, pointer_, *log_)) throw Error(file_ + ": " + excerpt(*key) + ": unknown key");
}

ConfigDocument::ConfigDocument(std::string file, nlohmann::json json)
    : file_(std::move(file)), state_(std::make_shared<ConfigState>()) {
  state_->document = std::move(json);
}

ConfigNode ConfigDocument::root() const {
  if (!state_->document.is_object()) throw Error(file_ + ": the configuration must be a JSON object");
  return ConfigNode(&state_->document, file_, "", state_);
}

void apply_override(nlohmann::json& json, const std::string& assignment, const std::string& file) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    throw Error(file + ": --set " + excerpt(assignment) + ": expected KEY=VALUE");
  const std::string key = assignment.substr(0, equals);
  const std::string shown = excerpt(key);
  const std::string text = assignment.substr(equals + 1);
  nlohmann::json value;
  try {
    value = parse_guarded(text, file + ": --set " + shown);
  } catch (const nlohmann::json::exception&) {
    value = text;  // not JSON: a plain string
  }

  set_dotted(json, key, std::move(value), file + ": --set " + shown);
}

ConfigDocument parse_config(std::string_view text, std::string name, std::span<const std::string> overrides) {
  nlohmann::json json;
  try {
    json = parse_guarded(text, name);
  } catch (const nlohmann::json::exception& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 3, column 5: ...";
    // drop the bracketed prefix, keep the position and reason.
    std::string what = e.what();
    const auto prefix_end = what.find("] ");
    throw Error(
        name + ": invalid JSON: " + excerpt(prefix_end == std::string::npos ? what : what.substr(prefix_end + 2), 160));
  }
  for (const std::string& assignment : overrides) apply_override(json, assignment, name);
  return ConfigDocument(std::move(name), std::move(json));
}

ConfigDocument load_config(const std::filesystem::path& path, std::span<const std::string> overrides) {
  std::error_code ignored;
  if (std::filesystem::is_directory(path, ignored))
    throw Error(path.string() + ": is a directory, expected a JSON file");
  return parse_config(read_input_file(path, max_config_bytes, "configuration file"), path.string(), overrides);
}

}  // namespace polargrain
