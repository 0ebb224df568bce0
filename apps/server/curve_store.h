#pragma once
// The server's curves: each a design (vertices with projection directions, world coordinates) and
// drawing parameters, and the curve last drawn from it onto the cloud (method.md A.5-A.7). Shared by
// every client (browser tab) of one server. Drawing runs outside the lock, so long curves never
// block other requests; of two overlapping updates of one curve, the one that started last wins.
// Each curve has an IncrementalDrawer, so that a redraw after an edit projects only the nodes whose
// rays changed (the answer is a full draw's, bit for bit).
#include <cloudcurves/draw/draw_curve.h>
#include <cloudcurves/draw/incremental_draw.h>
#include <cloudcurves/export/curves.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "json_input.h"
#include "request_params.h"

namespace cloudcurves::server {

struct CurveLimits {
  std::size_t max_curves = 256;      // curves in the store
  std::size_t max_vertices = 4096;   // design vertices per curve
  std::size_t max_nodes = 100000;    // DrawOptions::max_nodes
};

class CurveStore {
 public:
  // `context` (the loaded cloud's) must outlive the store.
  CurveStore(const ProjectionContext& context, const CurveLimits& limits);

  // parse_curve_spec (request_params.h) with this store's vertex limit.
  CurveSpec parse(const app::JsonInput& in, const nlohmann::json& j, const std::string& where) const;

  // Each returns the curve as stored afterwards (see curve_json). Throw HttpError: 404 unknown
  // id, 409 id taken, 413 too many curves, 422 a design the library refuses (message from it).
  nlohmann::json create(CurveSpec spec);
  nlohmann::json update(const std::string& id, CurveSpec spec);
  void remove(const std::string& id);
  // A new curve: curve `id`'s vertices and directions reflected across the plane, drawn onto the
  // cloud again with its mode, gamma, degree, method and closedness, named "NAME (mirrored)".
  nlohmann::json mirror(const std::string& id, const MirrorPlane& plane);
  nlohmann::json get(const std::string& id) const;
  nlohmann::json list() const;  // {"curves": [...]} in creation order

  // {"polylines": [...]}: a DESIGN.json that `cloudcurves draw` reads, with mode/gamma/degree,
  // closed, name and hidden.
  nlohmann::json design() const;
  // Replaces every curve at once (all drawn first; nothing changes if one fails).
  nlohmann::json replace_all(std::vector<CurveSpec> specs);

  // The drawn curves with at least 2 points, for write_curves; `ids` empty: all.
  std::vector<ExportedCurve> exported(const std::vector<std::string>& ids) const;

 private:
  struct Drawn {
    nlohmann::json json;    // the response for this revision
    ExportedCurve curve;    // world coordinates; points empty when fewer than 2
  };
  struct Entry {
    CurveSpec spec;
    std::uint64_t revision = 0;
    std::uint64_t order = 0;
    Drawn drawn;
    std::shared_ptr<IncrementalDrawer> drawer;  // shared with draws in flight
  };
  Drawn draw(const CurveSpec& spec, std::uint64_t revision, IncrementalDrawer& drawer) const;
  std::vector<const Entry*> ordered() const;  // caller holds mutex_

  const ProjectionContext& context_;
  CurveLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> curves_;
  std::atomic<std::uint64_t> next_revision_{1};
  std::uint64_t next_order_ = 1;
  std::uint64_t next_name_ = 1;
};

}  // namespace cloudcurves::server
