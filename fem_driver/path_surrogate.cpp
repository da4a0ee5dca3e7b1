#include "fem_driver/path_surrogate.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.hpp"

namespace polargrain::fem {

namespace {

namespace k = component;
constexpr std::array<int, 4> strain_components = {k::gamma11, k::gamma22, k::gamma12, k::gamma21};

}  // namespace

namespace {

using Point = std::array<double, 6>;

/// Squared distance from x to the box [low, high]: for a point p of the box, the same sum
/// (in the same order) as the point's squared distance sum_c (x_c - p_c)^2 with each term
/// replaced by a smaller one (0 where x is inside): rounding being monotone, it is <= the
/// computed squared distance of every point in the box.
double box_distance(const Point& x, const Point& low, const Point& high) {
  double result = 0.0;
  for (std::size_t c = 0; c < 6; ++c) {
    if (x[c] < low[c]) {
      const double diff = x[c] - low[c];
      result += diff * diff;
    } else if (x[c] > high[c]) {
      const double diff = x[c] - high[c];
      result += diff * diff;
    }
  }
  return result;
}

/// The k nearest so far, ascending; a new point goes after the ones at the same distance
/// and enters only when nearer than the k-th (nanoflann's KNNResultSet).
struct Nearest {
  std::size_t capacity = 0, count = 0;
  std::array<std::size_t, max_neighbours + 1> ids{};
  std::array<double, max_neighbours + 1> squared{};
  double worst() const { return count < capacity ? std::numeric_limits<double>::max() : squared[capacity - 1]; }
  void add(double d, std::size_t id) {
    std::size_t i = count;
    for (; i > 0 && squared[i - 1] > d; --i) {
      if (i < capacity) {
        squared[i] = squared[i - 1];
        ids[i] = ids[i - 1];
      }
    }
    if (i < capacity) {
      squared[i] = d;
      ids[i] = id;
    }
    if (count < capacity) ++count;
  }
};

}  // namespace

// The index: nanoflann builds the k-d tree (its middle splits, leaves of at most
// options.leaf_size samples) over the scaled points; the tree is then flattened into Node
// (preorder, the first child right after its parent) with each node's tight bounding box,
// and the points and PathSurrogate::samples_ are stored in leaf order, so that a leaf's
// points are contiguous (nanoflann reads them through its index array vAcc: a cache miss
// per point at 48 000 samples). The search (descend) is nanoflann's searchLevel on the
// flat nodes -- the same children in the same order, the same cell bound -- with two exact
// shortcuts; the neighbours, their order and their squared distances (summed over the six
// coordinates in order, as nanoflann's L2_Simple_Adaptor) are nanoflann's, and a plain
// brute-force search's (tests/fem_driver/surrogate_test.cpp).
struct PathSurrogate::Index {
  struct Node {
    Point low{}, high{};        ///< the tight box of the node's points
    std::size_t begin = 0, end = 0;  ///< its points [begin, end) (leaf order)
    std::size_t second = 0;     ///< inner node: position of the second child (the first is next)
    int feature = -1;           ///< inner node: nanoflann's split coordinate; -1 for a leaf
    double divlow = 0.0, divhigh = 0.0;  ///< inner node: nanoflann's split values
  };
  std::vector<Point> points;          ///< leaf order
  std::vector<std::size_t> original;  ///< original[j]: where leaf slot j was in the samples as given
  std::vector<Node> nodes;            ///< nodes[0] is the root

  // nanoflann's dataset adaptor (used while building only).
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Index>, Index, 6, std::size_t>;

  /// Appends the subtree of `from` (its points already in leaf order) and returns its position.
  std::size_t flatten(const Tree::Node* from);
  /// The nearest to x into result.
  void search(const Point& x, Nearest& result) const;
  void descend(std::size_t at, const Point& x, Nearest& result, double cell_distance, Point& cell) const;
};

std::size_t PathSurrogate::Index::flatten(const Tree::Node* from) {
  const std::size_t at = nodes.size();
  nodes.emplace_back();
  if (from->child1 == nullptr && from->child2 == nullptr) {
    Node& leaf = nodes[at];
    leaf.begin = from->node_type.lr.left;
    leaf.end = from->node_type.lr.right;
    leaf.low = leaf.high = points[leaf.begin];
    for (std::size_t i = leaf.begin; i < leaf.end; ++i)
      for (std::size_t c = 0; c < 6; ++c) {
        leaf.low[c] = std::min(leaf.low[c], points[i][c]);
        leaf.high[c] = std::max(leaf.high[c], points[i][c]);
      }
    return at;
  }
  const std::size_t first = flatten(from->child1);
  const std::size_t second = flatten(from->child2);
  Node& node = nodes[at];  // after the recursion: emplace_back may have moved the nodes
  node.feature = from->node_type.sub.divfeat;
  node.divlow = from->node_type.sub.divlow;
  node.divhigh = from->node_type.sub.divhigh;
  node.second = second;
  node.begin = std::min(nodes[first].begin, nodes[second].begin);
  node.end = std::max(nodes[first].end, nodes[second].end);
  for (std::size_t c = 0; c < 6; ++c) {
    node.low[c] = std::min(nodes[first].low[c], nodes[second].low[c]);
    node.high[c] = std::max(nodes[first].high[c], nodes[second].high[c]);
  }
  return at;
}

void PathSurrogate::Index::search(const Point& x, Nearest& result) const {
  // nanoflann's findNeighbors: the cell distance starts as the distance to the root's box.
  Point cell{};
  double cell_distance = 0.0;
  for (std::size_t c = 0; c < 6; ++c) {
    if (x[c] < nodes[0].low[c]) {
      const double t = x[c] - nodes[0].low[c];
      cell_distance += (cell[c] = t * t);
    } else if (x[c] > nodes[0].high[c]) {
      const double t = x[c] - nodes[0].high[c];
      cell_distance += (cell[c] = t * t);
    }
  }
  descend(0, x, result, cell_distance, cell);
}

// nanoflann's searchLevel, with two exact shortcuts: a leaf whose tight box is no nearer
// than the current k-th distance is not scanned, and a point whose first three squared
// differences already reach it is dropped (the sum only grows). Neither skips a point that
// would have entered the result.
void PathSurrogate::Index::descend(std::size_t at, const Point& x, Nearest& result, double cell_distance,
                                   Point& cell) const {
  const Node& node = nodes[at];
  if (node.feature < 0) {
    if (box_distance(x, node.low, node.high) >= result.worst()) return;
    for (std::size_t i = node.begin; i < node.end; ++i) {
      const Point& p = points[i];
      double d = 0.0;
      for (std::size_t c = 0; c < 3; ++c) {
        const double diff = x[c] - p[c];
        d += diff * diff;
      }
      if (d >= result.worst()) continue;
      for (std::size_t c = 3; c < 6; ++c) {
        const double diff = x[c] - p[c];
        d += diff * diff;
      }
      if (d < result.worst()) result.add(d, i);
    }
    return;
  }
  const auto f = static_cast<std::size_t>(node.feature);
  const double value = x[f];
  const bool low_first = (value - node.divlow) + (value - node.divhigh) < 0;
  const std::size_t first = low_first ? at + 1 : node.second, second = low_first ? node.second : at + 1;
  const double gap = low_first ? value - node.divhigh : value - node.divlow;
  descend(first, x, result, cell_distance, cell);
  // The second child's cell: this coordinate's part of the cell distance becomes the gap's.
  const double kept = cell[f];
  const double other = cell_distance + gap * gap - kept;
  if (other <= result.worst()) {
    cell[f] = gap * gap;
    descend(second, x, result, other, cell);
    cell[f] = kept;
  }
}

void shepard_weights(std::span<const double> distances, double power, std::span<double> w) {
  if (w.size() != distances.size()) throw Error("shepard_weights: sizes differ");
  if (distances.empty()) return;
  const std::size_t zeros = static_cast<std::size_t>(std::count(distances.begin(), distances.end(), 0.0));
  if (zeros > 0) {
    // At a stored sample the interpolant is that sample (the limit d -> 0 of the weights).
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = distances[i] == 0.0 ? 1.0 / static_cast<double>(zeros) : 0.0;
    return;
  }
  // Relative to the nearest distance, so that d^-p neither overflows nor underflows.
  const double nearest = *std::min_element(distances.begin(), distances.end());
  double sum = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) sum += (w[i] = std::pow(nearest / distances[i], power));
  for (double& x : w) x /= sum;
}

void modified_shepard_weights(std::span<const double> distances, double R, double power, std::span<double> w) {
  if (w.size() != distances.size()) throw Error("modified_shepard_weights: sizes differ");
  const std::size_t zeros = static_cast<std::size_t>(std::count(distances.begin(), distances.end(), 0.0));
  if (zeros > 0) {
    shepard_weights(distances, power, w);  // at a sample: that sample
    return;
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i)
    sum += (w[i] = std::pow(std::max(R - distances[i], 0.0) / (R * distances[i]), power));
  for (double& x : w) x /= sum;
}

PathSurrogate::PathSurrogate(std::vector<SurrogateSample> samples, SurrogateOptions options)
    : options_(options), samples_(std::move(samples)) {
  if (!(options_.length_scale > 0.0) || !std::isfinite(options_.length_scale))
    throw Error("path surrogate: the length scale must be positive");
  if (options_.neighbours < 1 || options_.neighbours > max_neighbours) throw Error("path surrogate: neighbours must be in [1, 64]");
  if (!(options_.power > 0.0)) throw Error("path surrogate: the weight power must be positive");
  if (options_.leaf_size < 1) throw Error("path surrogate: the leaf size must be at least 1");
  if (samples_.empty()) throw Error("path surrogate: no samples");
  rebuild();
}

PathSurrogate::~PathSurrogate() = default;
PathSurrogate::PathSurrogate(PathSurrogate&&) noexcept = default;
PathSurrogate& PathSurrogate::operator=(PathSurrogate&&) noexcept = default;

std::size_t PathSurrogate::size() const { return samples_.size(); }

std::array<double, 6> PathSurrogate::scaled(const Vector7& E) const {
  return {E[strain_components[0]], E[strain_components[1]], E[strain_components[2]], E[strain_components[3]],
          options_.length_scale * E[k::kappa31], options_.length_scale * E[k::kappa32]};
}

namespace {

void check_finite(const std::vector<SurrogateSample>& samples) {
  for (const auto& s : samples)
    if (!s.E.allFinite() || !s.S.allFinite() || !s.D.allFinite())
      throw Error("path surrogate: a sample has non-finite values");
}

}  // namespace

// samples_ in the order they came in -> the tree, then samples_ and the points in leaf order.
void PathSurrogate::rebuild() {
  check_finite(samples_);
  auto index = std::make_unique<Index>();
  index->points.reserve(samples_.size());
  for (const auto& s : samples_) index->points.push_back(scaled(s.E));
  Index::Tree tree(6, *index, nanoflann::KDTreeSingleIndexAdaptorParams(options_.leaf_size));
  tree.buildIndex();
  const std::vector<std::size_t>& order = tree.vAcc;
  std::vector<SurrogateSample> sorted;
  sorted.reserve(samples_.size());
  std::vector<Point> points(samples_.size());
  for (std::size_t j = 0; j < order.size(); ++j) {
    sorted.push_back(std::move(samples_[order[j]]));
    points[j] = index->points[order[j]];
  }
  index->original = order;
  index->points = std::move(points);
  index->nodes.reserve(2 * (samples_.size() / std::max<std::size_t>(options_.leaf_size / 2, 1) + 1));
  index->flatten(tree.root_node);
  samples_ = std::move(sorted);
  index_ = std::move(index);
}

void PathSurrogate::add(const std::vector<SurrogateSample>& samples) {
  if (samples.empty()) return;
  check_finite(samples);  // before anything changes
  // Back to the order the samples came in, so that the tree is the one a fresh surrogate
  // over all the samples builds.
  std::vector<SurrogateSample> all(samples_.size());
  for (std::size_t j = 0; j < samples_.size(); ++j) all[index_->original[j]] = std::move(samples_[j]);
  all.insert(all.end(), samples.begin(), samples.end());
  samples_ = std::move(all);
  rebuild();
}

std::size_t PathSurrogate::nearest(const Vector7& E, std::size_t count, std::span<std::size_t> ids,
                                   std::span<double> distances) const {
  if (count > max_neighbours + 1) throw Error("path surrogate: at most max_neighbours + 1 nearest samples");
  Nearest result;
  result.capacity = std::min(count, samples_.size());
  if (result.capacity == 0) return 0;
  if (ids.size() < result.capacity || distances.size() < result.capacity)
    throw Error("path surrogate: nearest: the output spans are too short");
  index_->search(scaled(E), result);
  for (std::size_t i = 0; i < result.count; ++i) {
    ids[i] = index_->original[result.ids[i]];
    distances[i] = std::sqrt(result.squared[i]);
  }
  return result.count;
}

SurrogateAnswer PathSurrogate::query(const Vector7& E) const {
  const std::array<double, 6> x = scaled(E);
  // k + 1 neighbours: the (k+1)-th distance R makes the weights continuous (below).
  const std::size_t want = std::min(options_.neighbours + 1, samples_.size());
  Nearest nearest;
  nearest.capacity = want;
  index_->search(x, nearest);
  const auto& ids = nearest.ids;
  std::array<double, max_neighbours + 1> distances{}, w{};
  std::size_t found = nearest.count;
  for (std::size_t i = 0; i < found; ++i) distances[i] = std::sqrt(nearest.squared[i]);
  if (found > options_.neighbours) {
    // Franke-Nielson's modified Shepard weights ((R - d_i)_+ / (R d_i))^p with R the
    // (k+1)-th distance: a sample enters or leaves the k nearest with weight 0, so S(E) is
    // continuous where the neighbour set changes (plain d^-p jumps there, which stalls the
    // FEM's fixed-point iteration). Ties at R (every (R - d_i) = 0) fall back to plain.
    const double R = distances[options_.neighbours];
    found = options_.neighbours;
    bool any = false;
    for (std::size_t i = 0; i < found; ++i) any = any || distances[i] < R;
    if (any) {
      modified_shepard_weights(std::span(distances.data(), found), R, options_.power, std::span(w.data(), found));
    } else {
      shepard_weights(std::span(distances.data(), found), options_.power, std::span(w.data(), found));
    }
  } else {
    shepard_weights(std::span(distances.data(), found), options_.power, std::span(w.data(), found));
  }
  SurrogateAnswer a;
  a.distance = found > 0 ? *std::min_element(distances.begin(), distances.begin() + static_cast<std::ptrdiff_t>(found)) : INFINITY;
  for (std::size_t i = 0; i < found; ++i) {
    if (w[i] == 0.0) continue;
    const SurrogateSample& s = samples_[ids[i]];
    a.S.noalias() += w[i] * (s.S + s.D * (E - s.E));
    a.tangent.noalias() += w[i] * s.D;
    ++a.used;
  }
  return a;
}

}  // namespace polargrain::fem
