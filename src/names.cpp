#include <cloudcurves/names.h>

#include <cloudcurves/core/error.h>

namespace cloudcurves {

namespace {

template <class E>
E find_name(std::string_view text) {
  for (const Name<E>& n : names<E>())
    if (text == n.name) return n.value;
  throw Error("unknown " + std::string(kind_name<E>()) + " \"" + std::string(text) + "\" (expected " + name_list<E>() +
              ")");
}

}  // namespace

#define CLOUDCURVES_TABLE(E, KIND, ...)                        \
  template <>                                                  \
  const std::vector<Name<E>>& names<E>() {                     \
    static const std::vector<Name<E>> table = {__VA_ARGS__};   \
    return table;                                              \
  }                                                            \
  template <>                                                  \
  const char* kind_name<E>() {                                 \
    return KIND;                                               \
  }                                                            \
  template <>                                                  \
  E parse_name<E>(std::string_view text) {                     \
    return find_name<E>(text);                                 \
  }

CLOUDCURVES_TABLE(DrawMode, "mode",
                  {DrawMode::explicit_segments, "explicit", "polyline, explicit (Def. 2)"},
                  {DrawMode::subdivide, "subdivide", "polyline, subdivided (Def. 3)"},
                  {DrawMode::smooth, "smooth", "polyline, smooth (Def. 4)"},
                  {DrawMode::spline, "spline", "spline (Def. 5)"},
                  {DrawMode::smooth_spline, "smooth-spline", "smooth spline (Def. 6)"})
CLOUDCURVES_TABLE(ProjectionMethod, "method",
                  {ProjectionMethod::robust, "robust", "scale-aware weights + local surface fit"},
                  {ProjectionMethod::paper, "paper", "method.md A.3 exactly"})
CLOUDCURVES_TABLE(ProjectionStatus, "projection status",
                  {ProjectionStatus::converged, "converged", "the iteration converged"},
                  {ProjectionStatus::cloud_point, "cloud-point", "the vertex sits on a cloud point"},
                  {ProjectionStatus::iteration_cap, "iteration-cap", "stopped at the iteration cap"},
                  {ProjectionStatus::miss, "miss", "the ray misses the cloud"})
CLOUDCURVES_TABLE(CurveStatus, "curve status",
                  {CurveStatus::complete, "complete", "every node hit the cloud"},
                  {CurveStatus::partial, "partial", "some nodes missed and were dropped"},
                  {CurveStatus::failed, "failed", "fewer than 2 nodes hit the cloud"})
CLOUDCURVES_TABLE(FeatureType, "feature type",
                  {FeatureType::ridge, "ridge", "convex crease"},
                  {FeatureType::valley, "valley", "concave crease"})
CLOUDCURVES_TABLE(JunctionRule, "junction rule",
                  {JunctionRule::continue_, "continue", "lines that continue each other stay one"},
                  {JunctionRule::split, "split", "every junction ends every branch (method.md B.8)"})
CLOUDCURVES_TABLE(IllustrationStyle, "style",
                  {IllustrationStyle::lithic, "lithic", "black line drawing"},
                  {IllustrationStyle::analysis, "analysis", "ridges red, valleys blue over the points"})
CLOUDCURVES_TABLE(PointStatus, "point status",
                  {PointStatus::ok, "ok", "estimated"},
                  {PointStatus::too_few_neighbours, "too-few-neighbours", "too few neighbours kept"},
                  {PointStatus::degenerate_normal, "degenerate-normal", "no tangent plane"},
                  {PointStatus::degenerate_fit, "degenerate-fit", "singular cubic fit"})
CLOUDCURVES_TABLE(NormalMethod, "normal method",
                  {NormalMethod::quadric, "quadric", "PCA refined by a local quadric"},
                  {NormalMethod::pca, "pca", "method.md B.1 as written"})
CLOUDCURVES_TABLE(OrientationMethod, "orientation",
                  {OrientationMethod::visibility, "visibility", "regions voted by rays"},
                  {OrientationMethod::outward, "outward", "the sign of the outward flux"},
                  {OrientationMethod::viewpoint, "viewpoint", "towards a viewpoint"},
                  {OrientationMethod::input_normals, "input", "the signs of the file's normals"})
CLOUDCURVES_TABLE(SmoothingMethod, "smoothing",
                  {SmoothingMethod::gaussian, "gaussian", "Laplacian steps"},
                  {SmoothingMethod::taubin, "taubin", "lambda|mu pairs"})
#undef CLOUDCURVES_TABLE

// The modules' own to_string functions, written through the table.
const char* to_string(DrawMode mode) { return name_of(mode); }
const char* to_string(CurveStatus status) { return name_of(status); }
const char* to_string(ProjectionStatus status) { return name_of(status); }
const char* to_string(ProjectionMethod method) { return name_of(method); }
const char* to_string(FeatureType type) { return name_of(type); }
const char* to_string(IllustrationStyle style) { return name_of(style); }
const char* to_string(JunctionRule rule) { return name_of(rule); }
const char* status_name(PointStatus status) { return name_of(status); }
DrawMode parse_draw_mode(std::string_view name) { return parse_name<DrawMode>(name); }
IllustrationStyle parse_illustration_style(const std::string& name) { return parse_name<IllustrationStyle>(name); }

}  // namespace cloudcurves
