#include "fem_driver/gmsh_reader.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"

namespace polargrain::fem {

namespace {

class Tokens {
 public:
  Tokens(std::istream& in, std::string file) : in_(in), file_(std::move(file)) {}
  std::string word(const char* what) {
    std::string w;
    if (!(in_ >> w)) fail(std::string("unexpected end of file while reading ") + what);
    return w;
  }
  long long integer(const char* what) {
    const std::string w = word(what);
    try {
      std::size_t used = 0;
      const long long v = std::stoll(w, &used);
      if (used != w.size()) throw std::invalid_argument(w);
      return v;
    } catch (const std::exception&) {
      fail(std::string("expected an integer for ") + what + ", got '" + w + "'");
    }
  }
  double real(const char* what) {
    const std::string w = word(what);
    try {
      std::size_t used = 0;
      const double v = std::stod(w, &used);
      if (used != w.size() || !std::isfinite(v)) throw std::invalid_argument(w);
      return v;
    } catch (const std::exception&) {
      fail(std::string("expected a finite number for ") + what + ", got '" + w + "'");
    }
  }
  /// The rest of the current line (for quoted physical names).
  std::string line() {
    std::string l;
    std::getline(in_, l);
    return l;
  }
  void expect(const std::string& token) {
    const std::string w = word(token.c_str());
    if (w != token) fail("expected " + token + ", got '" + w + "'");
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(file_ + ": gmsh: " + message);
  }

 private:
  std::istream& in_;
  std::string file_;
};

/// Physical tags of the entities of one dimension: entity tag -> physical tags.
using EntityPhysicals = std::map<int, std::vector<int>>;

void skip_section(Tokens& t, const std::string& name) {
  const std::string end = "$End" + name.substr(1);
  while (t.word(name.c_str()) != end) {
  }
}

}  // namespace

Mesh read_gmsh(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw Error(file + ": cannot open mesh file");
  Tokens t(in, file);

  std::map<int, std::string> physical_names;  // (dim 1) tag -> name
  EntityPhysicals curve_physicals;
  std::unordered_map<long long, int> node_index;
  std::vector<std::array<long long, 4>> quads;
  std::vector<long long> quad_tags;
  std::vector<std::pair<int, std::array<long long, 2>>> lines;  // curve entity, node tags
  Mesh mesh;
  bool have_format = false, have_nodes = false, have_elements = false;

  std::string section;
  while (in >> section) {
    if (section == "$MeshFormat") {
      const std::string version = t.word("version");
      const long long binary = t.integer("file type");
      t.integer("data size");
      if (version != "4.1") t.fail("only MSH version 4.1 is supported, got " + version);
      if (binary != 0) t.fail("only ASCII .msh files are supported (file type is binary)");
      t.expect("$EndMeshFormat");
      have_format = true;
    } else if (section == "$PhysicalNames") {
      const long long n = t.integer("number of physical names");
      for (long long k = 0; k < n; ++k) {
        const long long dim = t.integer("physical dimension");
        const long long tag = t.integer("physical tag");
        std::string rest = t.line();
        const auto a = rest.find('"'), b = rest.rfind('"');
        if (a == std::string::npos || b == a) t.fail("physical name must be quoted");
        if (dim == 1) physical_names[static_cast<int>(tag)] = rest.substr(a + 1, b - a - 1);
      }
      t.expect("$EndPhysicalNames");
    } else if (section == "$Entities") {
      const long long n_points = t.integer("number of points");
      const long long n_curves = t.integer("number of curves");
      const long long n_surfaces = t.integer("number of surfaces");
      const long long n_volumes = t.integer("number of volumes");
      if (n_volumes != 0) t.fail("3D meshes are not supported (volume entities present)");
      for (long long k = 0; k < n_points; ++k) {
        t.integer("point tag");
        for (int c = 0; c < 3; ++c) t.real("point coordinate");
        const long long np = t.integer("number of physical tags");
        for (long long p = 0; p < np; ++p) t.integer("physical tag");
      }
      auto read_entity = [&](EntityPhysicals* physicals) {
        const long long tag = t.integer("entity tag");
        for (int c = 0; c < 6; ++c) t.real("bounding box");
        const long long np = t.integer("number of physical tags");
        for (long long p = 0; p < np; ++p) {
          const long long ph = t.integer("physical tag");
          if (physicals) (*physicals)[static_cast<int>(tag)].push_back(static_cast<int>(std::llabs(ph)));
        }
        const long long nb = t.integer("number of bounding entities");
        for (long long b = 0; b < nb; ++b) t.integer("bounding entity");
      };
      for (long long k = 0; k < n_curves; ++k) read_entity(&curve_physicals);
      for (long long k = 0; k < n_surfaces; ++k) read_entity(nullptr);
      t.expect("$EndEntities");
    } else if (section == "$Nodes") {
      const long long blocks = t.integer("number of node blocks");
      const long long total = t.integer("number of nodes");
      t.integer("min node tag");
      t.integer("max node tag");
      mesh.nodes.reserve(static_cast<std::size_t>(std::max(0LL, total)));
      for (long long b = 0; b < blocks; ++b) {
        const long long dim = t.integer("entity dimension");
        t.integer("entity tag");
        const long long parametric = t.integer("parametric flag");
        const long long n = t.integer("nodes in block");
        std::vector<long long> tags(static_cast<std::size_t>(n));
        for (auto& tag : tags) tag = t.integer("node tag");
        for (long long k = 0; k < n; ++k) {
          const double x = t.real("node x"), y = t.real("node y"), z = t.real("node z");
          if (parametric)
            for (long long p = 0; p < dim; ++p) t.real("parametric coordinate");
          if (std::abs(z) > 1e-12 * (1.0 + std::abs(x) + std::abs(y)))
            t.fail("node " + std::to_string(tags[k]) + " has z = " + std::to_string(z) +
                   "; the mesh must lie in the x-y plane");
          if (!node_index.emplace(tags[k], static_cast<int>(mesh.nodes.size())).second)
            t.fail("node tag " + std::to_string(tags[k]) + " appears twice");
          mesh.nodes.emplace_back(x, y);
        }
      }
      if (static_cast<long long>(mesh.nodes.size()) != total)
        t.fail("$Nodes header announces " + std::to_string(total) + " nodes, found " +
               std::to_string(mesh.nodes.size()));
      t.expect("$EndNodes");
      have_nodes = true;
    } else if (section == "$Elements") {
      const long long blocks = t.integer("number of element blocks");
      t.integer("number of elements");
      t.integer("min element tag");
      t.integer("max element tag");
      for (long long b = 0; b < blocks; ++b) {
        const long long dim = t.integer("entity dimension");
        const long long entity = t.integer("entity tag");
        const long long type = t.integer("element type");
        const long long n = t.integer("elements in block");
        int nodes_per = 0;
        if (type == 15) nodes_per = 1;
        else if (type == 1) nodes_per = 2;
        else if (type == 3) nodes_per = 4;
        else if (dim == 2)
          t.fail("element type " + std::to_string(type) +
                 " in surface " + std::to_string(entity) +
                 " is not supported: only 4-node quadrilaterals (type 3); use Recombine and "
                 "first-order elements");
        else t.fail("element type " + std::to_string(type) + " is not supported");
        for (long long k = 0; k < n; ++k) {
          const long long tag = t.integer("element tag");
          std::array<long long, 4> v{};
          for (int a = 0; a < nodes_per; ++a) v[a] = t.integer("element node tag");
          if (type == 3) {
            quads.push_back(v);
            quad_tags.push_back(tag);
          } else if (type == 1) {
            lines.push_back({static_cast<int>(entity), {v[0], v[1]}});
          }
        }
      }
      t.expect("$EndElements");
      have_elements = true;
    } else if (!section.empty() && section[0] == '$') {
      skip_section(t, section);
    } else {
      t.fail("unexpected token '" + section + "' outside a section");
    }
  }
  if (!have_format) t.fail("no $MeshFormat section (not a .msh file?)");
  if (!have_nodes || !have_elements) t.fail("missing $Nodes or $Elements section (truncated?)");

  auto index_of = [&](long long tag) {
    const auto it = node_index.find(tag);
    if (it == node_index.end()) t.fail("element references unknown node tag " + std::to_string(tag));
    return it->second;
  };
  for (std::size_t e = 0; e < quads.size(); ++e) {
    std::array<int, 4> el{};
    for (int a = 0; a < 4; ++a) el[a] = index_of(quads[e][a]);
    mesh.elements.push_back(el);
  }
  mesh.element_labels = quad_tags;
  for (const auto& [entity, v] : lines) {
    const auto it = curve_physicals.find(entity);
    if (it == curve_physicals.end()) continue;
    for (int physical : it->second) {
      const auto name_it = physical_names.find(physical);
      const std::string name =
          name_it != physical_names.end() ? name_it->second : "physical_" + std::to_string(physical);
      mesh.boundaries[name].push_back({index_of(v[0]), index_of(v[1])});
    }
  }
  if (mesh.elements.empty()) t.fail("no 4-node quadrilateral elements found");
  validate_mesh(mesh, file);
  return mesh;
}

}  // namespace polargrain::fem
