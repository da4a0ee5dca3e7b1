#include "core/config_schema.hpp"

#include <cmath>
#include <exception>
#include <regex>
#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"

namespace polargrain {
namespace config_schema_detail {

thread_local ConfigRecorder* thread_recorder = nullptr;

// Array indices of a node path as "[]": every element of an array shares one schema.
std::string schema_path(const std::string& node) {
  static const std::regex index(R"(\[[0-9]+\])");
  return std::regex_replace(node, index, "[]");
}

std::string child_path(const std::string& parent, std::string_view key) {
  return parent.empty() ? std::string(key) : parent + "." + std::string(key);
}

std::string number_text(double v) { return fmt::format("{:.12g}", v); }

// The segments of a dotted node path ("probes[2].at" -> "probes", 2, "at"), to find the
// node's object in the document again.
struct PathSegment {
  std::string key;
  std::optional<std::size_t> index;
};
std::vector<PathSegment> segments_of(const std::string& node) {
  std::vector<PathSegment> out;
  std::string key;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const char c = node[i];
    if (c == '.') {
      if (!key.empty()) out.push_back({key, std::nullopt});
      key.clear();
    } else if (c == '[') {
      if (!key.empty()) out.push_back({key, std::nullopt});
      key.clear();
      const std::size_t end = node.find(']', i);
      out.push_back({"", static_cast<std::size_t>(std::stoull(node.substr(i + 1, end - i - 1)))});
      i = end;
    } else {
      key += c;
    }
  }
  if (!key.empty()) out.push_back({key, std::nullopt});
  return out;
}

}  // namespace config_schema_detail

// (Qualified, not `using`: in a unity batch with config.cpp the names would meet.)

ConfigRecorder::ConfigRecorder(bool probing) : probing_(probing), previous_(config_schema_detail::thread_recorder) {
  config_schema_detail::thread_recorder = this;
}

ConfigRecorder::~ConfigRecorder() { config_schema_detail::thread_recorder = previous_; }

ConfigRecorder* ConfigRecorder::active() { return config_schema_detail::thread_recorder; }

ConfigRecorder::Object& ConfigRecorder::object_at(const std::string& node) {
  const std::string path = config_schema_detail::schema_path(node);
  last_node_ = path;
  auto [it, inserted] = objects_.try_emplace(path);
  if (inserted) discovered_ = true;
  Object& object = it->second;
  if (object.last_run != run_) {
    object.last_run = run_;
    ++object.runs;
  }
  return object;
}

ConfigRecorder::Property& ConfigRecorder::property_at(const std::string& node, std::string_view key) {
  Object& object = object_at(node);
  auto [it, inserted] = object.properties.try_emplace(std::string(key));
  if (inserted) {
    object.order.emplace_back(key);
    discovered_ = true;
  }
  Property& p = it->second;
  if (p.last_run != run_) {
    p.last_run = run_;
    ++p.runs;
  }
  return p;
}

void ConfigRecorder::note(const std::string& node, std::string_view key, Kind kind, const NumberRange* range,
                          std::span<const std::string_view> choices, std::optional<std::size_t> size) {
  Property& p = property_at(node, key);
  if (p.kinds.insert(kind).second) discovered_ = true;
  if (kind == Kind::integer) p.integral = true;
  if (range != nullptr) p.range = *range;
  if (!choices.empty()) p.choices.assign(choices.begin(), choices.end());
  if (size) p.size = size;
  if (kind == Kind::object || kind == Kind::array)
    object_at(config_schema_detail::child_path(node, key) + (kind == Kind::array ? "[]" : ""));
}

void ConfigRecorder::note_default(const std::string& node, std::string_view key, const nlohmann::json& fallback,
                                  bool used) {
  property_at(node, key).fallback = fallback;
  if (used && !probing_) used_defaults_.push_back({node, {std::string(key), fallback}});
}

void ConfigRecorder::note_optional(const std::string& node, std::string_view key) {
  property_at(node, key).optional = true;
}

void ConfigRecorder::note_self(const std::string& node, Kind kind, const NumberRange* range) {
  Object& object = object_at(node);
  object.self_kinds.insert(kind);
  if (range != nullptr) object.self_range = *range;
}

void ConfigRecorder::note_map(const std::string& node) { object_at(node).map = true; }

void ConfigRecorder::note_verbatim(const std::string& node) {
  Object& object = object_at(node);
  if (!object.verbatim) discovered_ = true;
  object.verbatim = true;
}

void ConfigRecorder::note_failure(const std::string& node) {
  last_node_.clear();
  const std::string path = config_schema_detail::schema_path(node);
  if (path.empty()) return;  // a check across the root's sections; its keys are read in other runs
  Object& object = objects_[path];
  if (!object.open) discovered_ = true;
  object.open = true;
}

std::size_t ConfigRecorder::decide(const std::string& node, std::string_view key, std::size_t alternatives,
                                   std::size_t preferred) {
  const std::string id = config_schema_detail::schema_path(node) + "\n" + std::string(key) + "\n" +
                         std::to_string(alternatives);
  // Asked again in the same run (has("n_grains") == has("size"), then has("n_grains")): the same answer.
  if (const auto it = run_decisions_.find(id); it != run_decisions_.end()) return it->second;
  const std::size_t taken = take_decision(decisions_[id], alternatives, preferred);
  run_decisions_[id] = taken;
  return taken;
}

std::size_t ConfigRecorder::take_decision(Decision& d, std::size_t alternatives, std::size_t preferred) {
  d.alternatives = alternatives;
  const std::size_t first = preferred < alternatives ? preferred : 0;
  for (std::size_t step = 0; step < alternatives; ++step) {
    const std::size_t i = (first + step) % alternatives;
    if (d.taken.insert(i).second) {
      discovered_ = true;
      return i;
    }
  }
  // Every alternative taken once: rotate, so that what lies under each is explored again
  // (its own decisions take their untried alternatives then).
  return (first + static_cast<std::size_t>(run_ / 2)) % alternatives;
}

double ConfigRecorder::placeholder(const NumberRange& range, bool integral) {
  // Successive placeholders of a run increase on even runs and decrease on odd ones, so that
  // an order the reader checks between two keys (hole_radius < half_width) holds in one of them.
  const int k = placeholders_++;
  const double step = (run_ % 2 == 0) ? k + 1.0 : 1000.0 - k;
  const bool has_low = range.greater_than || range.at_least;
  const bool has_high = range.less_than || range.at_most;
  const double low = range.at_least ? *range.at_least : range.greater_than ? *range.greater_than : 0.0;
  const double high = range.at_most ? *range.at_most : range.less_than ? *range.less_than : 0.0;
  double x = 0.0;
  if (has_low && has_high && high - low < 1e6) {
    const double fraction = step / 1001.0;  // strictly inside (0, 1)
    x = low + (high - low) * fraction;
    if (integral) {
      x = std::ceil(x);
      if (x > high || (range.less_than && x >= high)) x = std::floor(low + (high - low) * 0.5);
      if (range.greater_than && x <= low) x = std::floor(low) + 1.0;
    }
  } else if (has_low) {
    x = std::max(low, 0.0) + step;
  } else if (has_high) {
    x = std::min(high, 0.0) - step;
  } else {
    x = step;
  }
  return integral ? std::round(x) : x;
}

const nlohmann::json& ConfigRecorder::hold(nlohmann::json value) {
  held_.push_back(std::make_unique<nlohmann::json>(std::move(value)));
  return *held_.back();
}

void ConfigRecorder::begin_run(int run) {
  run_ = run;
  placeholders_ = 0;
  run_decisions_.clear();
  discovered_ = false;
  last_node_.clear();
}

bool ConfigRecorder::end_run(bool failed) {
  // A run stopped by an error that no fail() reported (a file the reader opened) leaves the
  // object it was reading open.
  if (failed && !last_node_.empty()) note_failure(last_node_);
  if (!failed) {
    for (auto& [path, object] : objects_) {
      if (object.last_run != run_) continue;
      ++object.completed_runs;
      for (auto& [key, p] : object.properties)
        if (p.last_run == run_) ++p.completed_runs;
    }
  }
  return discovered_;
}

std::size_t ConfigRecorder::widest_decision() const {
  std::size_t widest = 1;
  for (const auto& [name, d] : decisions_) widest = std::max(widest, d.alternatives);
  return widest;
}

nlohmann::json ConfigRecorder::property_schema(const std::string& path, const Property& p) const {
  std::vector<nlohmann::json> alternatives;
  auto with_range = [](nlohmann::json s, const NumberRange& r) {
    if (r.greater_than) s["exclusiveMinimum"] = *r.greater_than;
    if (r.at_least) s["minimum"] = *r.at_least;
    if (r.less_than) s["exclusiveMaximum"] = *r.less_than;
    if (r.at_most) s["maximum"] = *r.at_most;
    return s;
  };
  for (Kind kind : p.kinds) {
    switch (kind) {
      case Kind::number:
        if (!p.integral) alternatives.push_back(with_range({{"type", "number"}}, p.range));
        break;
      case Kind::integer: alternatives.push_back(with_range({{"type", "integer"}}, p.range)); break;
      case Kind::boolean: alternatives.push_back({{"type", "boolean"}}); break;
      case Kind::string: {
        nlohmann::json s = {{"type", "string"}};
        if (!p.choices.empty()) s["enum"] = p.choices;
        alternatives.push_back(s);
        break;
      }
      case Kind::numbers: {
        nlohmann::json s = {{"type", "array"}, {"items", with_range({{"type", "number"}}, p.range)}};
        if (p.size) s["minItems"] = s["maxItems"] = *p.size;
        alternatives.push_back(s);
        break;
      }
      case Kind::array: alternatives.push_back({{"type", "array"}, {"items", object_schema(path + "[]")}}); break;
      case Kind::object: alternatives.push_back(object_schema(path)); break;
      case Kind::any:
      case Kind::map: alternatives.push_back(nlohmann::json::object()); break;
    }
  }
  nlohmann::json s;
  if (alternatives.empty()) s = nlohmann::json::object();  // only asked whether it is there
  else if (alternatives.size() == 1) s = alternatives.front();
  else s = {{"anyOf", alternatives}};

  // The description says what the reader checks, in the words of its messages.
  std::string description;
  if (!p.choices.empty()) {
    description = "one of:";
    for (const std::string& c : p.choices) description += " " + c;
  } else if (p.kinds.count(Kind::integer) != 0) {
    description = "an integer";
  } else if (p.kinds.count(Kind::number) != 0) {
    description = "a finite number";
  } else if (p.kinds.count(Kind::numbers) != 0) {
    description = p.size ? fmt::format("{} numbers", *p.size) : std::string("an array of numbers");
  }
  const NumberRange& r = p.range;
  if (r.greater_than) description += " > " + config_schema_detail::number_text(*r.greater_than);
  if (r.at_least) description += " >= " + config_schema_detail::number_text(*r.at_least);
  if (r.less_than) description += " < " + config_schema_detail::number_text(*r.less_than);
  if (r.at_most) description += " <= " + config_schema_detail::number_text(*r.at_most);
  if (p.fallback) description += (description.empty() ? "" : "; ") + std::string("default ") + p.fallback->dump();
  if (!description.empty()) s["description"] = description;
  if (p.fallback) s["default"] = *p.fallback;
  return s;
}

nlohmann::json ConfigRecorder::object_schema(const std::string& path) const {
  const auto it = objects_.find(path);
  if (it == objects_.end()) return nlohmann::json::object();
  const Object& object = it->second;
  // Array elements (map values) read as values rather than objects, or as either.
  std::vector<nlohmann::json> values;
  for (Kind kind : object.self_kinds)
    values.push_back(kind == Kind::string ? nlohmann::json{{"type", "string"}} : nlohmann::json{{"type", "number"}});
  if (!values.empty() && object.properties.empty())
    return values.size() == 1 ? values.front() : nlohmann::json{{"anyOf", values}};
  nlohmann::json s = {{"type", "object"}};
  if (object.map) {
    // Keyed by names (boundaries): every value has the schema of the values read, which are
    // the seed's examples; the names themselves are free.
    nlohmann::json value = nlohmann::json::object();
    for (const std::string& key : object.order)
      if (!object.properties.at(key).kinds.empty())
        value = property_schema(config_schema_detail::child_path(path, key), object.properties.at(key));
    value.erase("default");
    s["additionalProperties"] = value;
    return s;
  }
  nlohmann::json properties = nlohmann::json::object();
  std::vector<std::string> required;
  for (const std::string& key : object.order) {
    const Property& p = object.properties.at(key);
    // Only asked whether it is there, never read: a key the reader refuses when present
    // (fem_driver's `compare` in a run config).
    if (p.kinds.empty()) continue;
    properties[key] = property_schema(config_schema_detail::child_path(path, key), p);
    // Required: never asked for with has(), no default, and read in every run that read the
    // object -- of the runs that ended without an error when there are such (a run stopped
    // early by an error has not read everything).
    const bool every_run = object.completed_runs > 0 ? p.completed_runs == object.completed_runs
                                                     : p.runs == object.runs;
    if (!p.optional && !p.fallback && every_run) required.push_back(key);
  }
  if (!properties.empty()) s["properties"] = properties;
  // An object read whole is checked by whatever takes it (the study's problem: a fem_driver
  // run config); the keys read one by one keep their schemas.
  const bool closed = !object.open && !object.verbatim;
  if (!required.empty() && closed) s["required"] = required;
  if (!object.map && closed) s["additionalProperties"] = false;
  if (values.empty()) return s;
  values.push_back(s);
  return {{"anyOf", values}};
}

nlohmann::json ConfigRecorder::schema(const std::string& title) const {
  nlohmann::json s = {{"$schema", "https://json-schema.org/draft/2020-12/schema"}, {"title", title}};
  s.update(object_schema(""));
  return s;
}

nlohmann::json ConfigRecorder::with_defaults(const nlohmann::json& document) const {
  nlohmann::json out = document;
  for (const auto& [node, entry] : used_defaults_) {
    nlohmann::json* at = &out;
    for (const config_schema_detail::PathSegment& segment : config_schema_detail::segments_of(node)) {
      if (segment.index) {
        if (!at->is_array() || *segment.index >= at->size()) {
          at = nullptr;
          break;
        }
        at = &(*at)[*segment.index];
      } else {
        if (!at->is_object() || !at->contains(segment.key)) {
          at = nullptr;
          break;
        }
        at = &(*at)[segment.key];
      }
    }
    // A node the reader made itself (a copy it validates) is not part of the document.
    if (at != nullptr && at->is_object() && !at->contains(entry.first)) (*at)[entry.first] = entry.second;
  }
  return out;
}

nlohmann::json config_schema(const ConfigReader& reader, const std::string& title, const nlohmann::json& seed) {
  ConfigRecorder recorder(true);
  const std::string probe_name = "(schema probe)";
  recorder.set_document(probe_name);
  // Until a full rotation of the widest decision (in both placeholder orders) finds nothing
  // new; the bound only guards against a reader whose decisions never run out.
  constexpr int max_runs = 2048;
  int run = 0;
  for (const nlohmann::json& start : seed.is_array() ? seed : nlohmann::json::array({seed})) {
    recorder.forget_decisions();
    int quiet_runs = 0;
    for (int runs = 0; runs < max_runs && quiet_runs < 2 * static_cast<int>(recorder.widest_decision()) + 2; ++runs) {
      recorder.begin_run(run++);
      bool failed = false;
      try {
        reader(ConfigDocument(probe_name, start));
      } catch (const std::exception&) {
        failed = true;
      }
      quiet_runs = recorder.end_run(failed) ? 0 : quiet_runs + 1;
    }
  }
  return recorder.schema(title);
}

nlohmann::json config_with_defaults(const ConfigDocument& document, const ConfigReader& reader) {
  ConfigRecorder recorder(false);
  recorder.set_document(document.file());
  reader(document);
  return recorder.with_defaults(document.resolved());
}

}  // namespace polargrain
