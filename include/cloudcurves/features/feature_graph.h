#pragma once
// A network of feature lines as a graph on cloud points (method.md B.6-B.8): vertices are point
// indices, edges the segments that line growing added. Cleaning (merging near-duplicate paths,
// removing short cycles, short branches and short lines) and splitting into branches between
// junctions work on it.
#include <cloudcurves/core/cloud.h>

#include <array>
#include <cstdint>
#include <vector>

namespace cloudcurves {

using GraphEdge = std::array<std::uint32_t, 2>;  // point indices, [0] < [1]

struct FeatureGraph {
  std::vector<GraphEdge> edges;  // sorted, no duplicates, no loops (see normalise)
};

// Sorts, orders each edge's ends, drops loops and duplicates.
void normalise(FeatureGraph& graph);
// The union of several graphs, normalised.
FeatureGraph merge(const std::vector<FeatureGraph>& graphs);

// Vertex degree per point index (size = max index + 1, or `size` if larger).
std::vector<std::uint32_t> degrees(const FeatureGraph& graph, std::size_t size = 0);

// Merges the parallel paths that growing along several axes and both ways leaves along one line:
// every vertex is mapped to the nearest vertex that is itself kept, lies within `radius` of it and
// across the line from it (the offset along `direction`, the line's direction there, at most
// `along`, so a line keeps its points along its length), strongest first (a
// non-maximum suppression; ties to the lower index), and edges are remapped. Then every edge that closes a cycle shorter than `min_cycle` (cloud units)
// is removed, weakest first (the weaker end's strength), so ladders and small triangles vanish
// while scar outlines, which are long loops, stay closed.
FeatureGraph thin(const FeatureGraph& graph, const std::vector<Vec3f>& positions, const std::vector<float>& strength,
                  const std::vector<Vec3f>& direction, double radius, double along, double min_cycle);

// A path between two junctions or free ends (or a closed loop), as point indices in order.
struct GraphBranch {
  std::vector<std::uint32_t> points;  // at least 2; a loop repeats its first point last
  bool closed = false;                // a loop with no junction on it
  int end_degree[2] = {0, 0};         // degree of the first and last point (1: free end)
  double length(const std::vector<Vec3f>& positions) const;
};

// Splits the graph at every vertex whose degree is not 2. Deterministic: branches in order of
// their first edge.
std::vector<GraphBranch> branches(const FeatureGraph& graph);

// Contracts every branch between two junctions shorter than `max_length` into one vertex (its
// strongest point), repeatedly: where lines cross, growing leaves a small cluster of junctions
// joined by short links, which should be one junction.
void merge_close_junctions(FeatureGraph& graph, const std::vector<Vec3f>& positions,
                           const std::vector<float>& strength, double max_length);

// What prune() removes (lengths in cloud units).
struct PruneOptions {
  double min_line = 0;         // connected components shorter than this (total edge length) go,
  double min_branch = 0;       // and branches from a free end to a junction shorter than this
  double strong = 0;           // a shorter component stays when its mean |strength| is at least
  double min_strong_line = 0;  // this and it is at least this long (0: never): a real short
                               // crease (a small facet, a notch) is strong and isolated, the
                               // debris pruning is for is weak
};

// Removes, repeatedly, branches from a free end to a junction shorter than `min_branch`, then
// connected components shorter than `min_line` (method.md B.6, last step). A junction keeps two
// branches: where all but one of its branches are short, the longest of those stays as the
// line's continuation, so that pruning takes side branches off a line and never eats the line.
// `strength` (per vertex, optional) keeps strong short components.
void prune(FeatureGraph& graph, const std::vector<Vec3f>& positions, const PruneOptions& o,
           const std::vector<float>* strength = nullptr);

}  // namespace cloudcurves
