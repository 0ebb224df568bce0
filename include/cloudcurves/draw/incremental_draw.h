#pragma once
// Redrawing a curve after an edit (a dragged, inserted or deleted vertex): draw_curve with the
// projections of the previous draw kept, keyed by each node's exact ray (origin and direction) and
// the projection options, so that only the nodes whose rays changed are projected again. Every
// other step of the drawing (node placement, subdivision, the spline, the smooth solve) runs
// whole, from the draw options as given, so the result is draw_curve's bit for bit and no draw
// option, present or future, can make a kept projection stale: a projection is a function of its
// ray, the projection options and the cloud alone. See docs/drawing.md, "Redrawing after an edit".
#include <cloudcurves/draw/draw_curve.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace cloudcurves {

struct RedrawStats {
  std::size_t projected = 0;  // rays projected anew
  std::size_t reused = 0;     // rays whose projection was kept from the previous redraw (or
                              // repeated within this one)
};

struct ProjectionCache;  // internal: kept projections, per projection options

// One drawer per curve. The context (its cloud) must outlive the drawer and must not change.
// Thread-safe: redraws of one drawer may run at once (each runs in full); the projections kept
// for the next are those of the redraw that began last, whatever order they finish in.
class IncrementalDrawer {
 public:
  explicit IncrementalDrawer(const ProjectionContext& context);
  ~IncrementalDrawer();

  // One redraw: projects through the drawer's projections as they were when it began and records
  // what it used. A Redraw belongs to one thread; keep() it (or drop it) when done.
  class Redraw {
   public:
    Redraw(Redraw&&) noexcept;
    Redraw& operator=(Redraw&&) noexcept;
    ~Redraw();
    // draw_curve(context, design, options), bit for bit; throws as draw_curve.
    DrawnCurve draw(const DesignPolyline& design, const DrawOptions& options);
    // project_points(context, rays, options), bit for bit; throws as project_points.
    std::vector<ProjectionResult> project(const std::vector<Ray>& rays, const ProjectionOptions& options);
    const RedrawStats& stats() const { return stats_; }

   private:
    friend class IncrementalDrawer;
    struct State;
    explicit Redraw(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
    RedrawStats stats_;
  };

  Redraw begin() const;
  // Keeps the projections `redraw` used (only those) for the next redraws, unless a redraw that
  // began later was kept already.
  void keep(Redraw&& redraw);
  // begin(), draw, keep(): the common case.
  DrawnCurve draw(const DesignPolyline& design, const DrawOptions& options, RedrawStats* stats = nullptr);
  // Forgets every kept projection.
  void clear();

 private:
  const ProjectionContext* context_;
  mutable std::mutex mutex_;
  std::shared_ptr<const ProjectionCache> kept_;
  mutable std::uint64_t began_ = 0;
  std::uint64_t kept_sequence_ = 0;
};

}  // namespace cloudcurves
