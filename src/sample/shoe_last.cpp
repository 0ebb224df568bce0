// The shoe last's implicit function (docs/samples.md section 2). One template, evaluated in double
// and in forward-mode derivatives (Jet), so the normals are exact.
#include <cloudcurves/sample/shoe_last.h>

#include <cloudcurves/core/error.h>
#include <cloudcurves/sample/surface_sampler.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace cloudcurves::sample {
namespace {

// Value and derivative: G = Vec3d for the gradient with respect to the point's coordinates, G =
// double for the derivative along a ray (the radius' Newton steps: half the work).
inline void set_zero(double& g) { g = 0; }
inline void set_zero(Vec3d& g) { g.setZero(); }

template <class G>
struct JetT {
  double v;
  G g;
  JetT(double value = 0) : v(value) { set_zero(g); }  // NOLINT: constants convert
  JetT(double value, const G& grad) : v(value), g(grad) {}
};
template <class G> JetT<G> operator+(const JetT<G>& a, const JetT<G>& b) { return {a.v + b.v, a.g + b.g}; }
template <class G> JetT<G> operator-(const JetT<G>& a, const JetT<G>& b) { return {a.v - b.v, a.g - b.g}; }
template <class G> JetT<G> operator-(const JetT<G>& a) { return {-a.v, -a.g}; }
template <class G> JetT<G> operator*(const JetT<G>& a, const JetT<G>& b) { return {a.v * b.v, a.v * b.g + b.v * a.g}; }
template <class G> JetT<G> operator/(const JetT<G>& a, const JetT<G>& b) {
  return {a.v / b.v, (a.g * b.v - a.v * b.g) / (b.v * b.v)};
}
template <class G> JetT<G> operator+(const JetT<G>& a, double b) { return {a.v + b, a.g}; }
template <class G> JetT<G> operator+(double a, const JetT<G>& b) { return {a + b.v, b.g}; }
template <class G> JetT<G> operator-(const JetT<G>& a, double b) { return {a.v - b, a.g}; }
template <class G> JetT<G> operator-(double a, const JetT<G>& b) { return {a - b.v, -b.g}; }
template <class G> JetT<G> operator*(const JetT<G>& a, double b) { return {a.v * b, a.g * b}; }
template <class G> JetT<G> operator*(double a, const JetT<G>& b) { return {a * b.v, a * b.g}; }
template <class G> JetT<G> operator/(const JetT<G>& a, double b) { return {a.v / b, a.g / b}; }
template <class G> JetT<G> operator/(double a, const JetT<G>& b) { return {a / b.v, (-a / (b.v * b.v)) * b.g}; }
template <class G> bool operator<(const JetT<G>& a, double b) { return a.v < b; }
template <class G> bool operator>(const JetT<G>& a, double b) { return a.v > b; }
template <class G> JetT<G> tanh(const JetT<G>& a) {
  const double t = std::tanh(a.v);
  return {t, (1 - t * t) * a.g};
}
// a^k for a >= 0 (zero derivative at a = 0, where the blends below only use k > 1).
template <class G> JetT<G> pow(const JetT<G>& a, double k) {
  if (a.v <= 0) return JetT<G>(0);
  const double p = std::pow(a.v, k);
  return {p, (k * p / a.v) * a.g};
}
// a^k with a varying exponent: d(a^k) = a^k (k' ln a + k a' / a).
template <class G> JetT<G> pow(const JetT<G>& a, const JetT<G>& k) {
  if (a.v <= 0) return JetT<G>(0);
  const double p = std::pow(a.v, k.v);
  return {p, p * (std::log(a.v) * k.g + (k.v / a.v) * a.g)};
}
template <class G> JetT<G> abs(const JetT<G>& a) { return a.v < 0 ? -a : a; }
template <class G> double value(const JetT<G>& a) { return a.v; }
using Jet = JetT<Vec3d>;
using RayJet = JetT<double>;
double value(double a) { return a; }
using std::abs;
using std::pow;
using std::tanh;

template <class T>
T positive(const T& a) {
  return a > 0 ? a : T(0);
}
template <class T>
T clamp01(const T& a) {
  return a < 0 ? T(0) : (a > 1 ? T(1) : a);
}
// The quintic smoothstep: C2, 0 below 0 and 1 above 1.
template <class T>
T smooth(const T& a) {
  const T t = clamp01(a);
  return t * t * t * (t * (6.0 * t - 15.0) + 10.0);
}

// A C1 cubic through (knots[i], values[i]) with Catmull-Rom slopes inside and flat ends; constant
// beyond the first and last knot.
template <class T, int N>
T profile(const T& s, const double (&knots)[N], const double (&values)[N]) {
  double slope[N];
  for (int i = 0; i < N; ++i)
    slope[i] = (i == 0 || i == N - 1) ? 0 : (values[i + 1] - values[i - 1]) / (knots[i + 1] - knots[i - 1]);
  const double sv = value(s);
  if (sv <= knots[0]) return T(values[0]);
  if (sv >= knots[N - 1]) return T(values[N - 1]);
  int i = 0;
  while (i < N - 2 && sv >= knots[i + 1]) ++i;
  const double h = knots[i + 1] - knots[i];
  const T t = (s - knots[i]) / h, t2 = t * t, t3 = t2 * t;
  return (2.0 * t3 - 3.0 * t2 + 1.0) * values[i] + (t3 - 2.0 * t2 + t) * (h * slope[i]) +
         (-2.0 * t3 + 3.0 * t2) * values[i + 1] + (t3 - t2) * (h * slope[i + 1]);
}

template <class T>
struct Section {
  T bottom, top, core, centre_y, medial, lateral;
};

constexpr double kMiddle = 0.45;             // the ends' blend starts here (fraction of the length)
constexpr double kToeEnd = 2.2, kHeelEnd = 3.5;  // exponents of the ends' blend
constexpr double kToeCap = 0.84;  // the toe's end blend starts here: a nose rounded over about
                                  // 0.16 of the length, not a long ellipse's sharp end
constexpr int kGuessBands = 64, kGuessSectors = 128;  // ShoeLast::guess_'s grid

// How much the ends' blend narrows the section at s (1 in the middle): the widths given at the
// ball and heel knots are divided by it so that the last is ball_width and heel_width wide there.
double end_factor(double s) {
  const double t = s > kMiddle ? std::max(0.0, (s - kToeCap) / (1 - kToeCap)) : (kMiddle - s) / kMiddle;
  const double e = s > kMiddle ? kToeEnd : kHeelEnd;
  return std::pow(1 - std::pow(t, e), 1 / e);
}

// The profiles along the length, s = 0 at the heel back, 1 at the toe tip.
template <class T>
Section<T> section_at(const ShoeLastShape& a, const T& s) {
  const double g = a.ground, bp = a.ball_position;
  Section<T> c;
  // Bottom: the heel seat, down the shank to the ball tread, up by the toe spring to the tip.
  const double spring_start = bp - 0.04;
  c.bottom = g + a.heel_height * (1.0 - smooth((s - 0.17) / (bp - 0.25))) +
             a.toe_spring * pow(positive((s - spring_start) / (1.0 - spring_start)), 2.4);
  const double cone = g + a.cone_height;
  const double tk[] = {0, 0.08, 0.30, 0.47, bp, 1.0};
  const double tv[] = {cone + 1, cone + 3, cone - 4, g + a.instep_height, g + a.ball_height,
                       g + a.toe_spring + a.toe_height};
  c.top = profile(s, tk, tv);
  c.core = c.bottom + 0.4 * (c.top - c.bottom);
  const double W = 0.5 * a.ball_width, h = 0.5 * a.heel_width;
  // The lateral outline curves out to the fifth metatarsal's head ahead of the waist; the medial
  // one runs straighter and fuller from the heel to the first metatarsal's head.
  const double lk[] = {0, 0.12, 0.42, bp - 0.04, 0.85, 1.0};
  const double lv[] = {h - 2, h / end_factor(0.12), h + 2, W / end_factor(bp - 0.04), W - 12, W - 32};
  const double mk[] = {0, 0.12, 0.45, bp + 0.02, 0.88, 1.0};
  const double mv[] = {h - 2, h / end_factor(0.12), 0.5 * (h + W) + 4, W / end_factor(bp + 0.02), W - 12, W - 31};
  c.lateral = profile(s, lk, lv);
  c.medial = profile(s, mk, mv);
  c.centre_y = 6.0 * smooth((s - 0.65) / 0.35);  // the toe points towards the big toe
  return c;
}


// The field: the sides and the top (a superellipse in the section, flatter on the cone) closed at
// the heel and the toe, then cut by the bottom with the sharp featherline blend. Coordinates with
// y already mirrored for a left last.
template <class T>
T last_field(const ShoeLastShape& a, const T& x, const T& y, const T& z) {
  const double L = a.length, xh = a.heel_back;
  const T s = (x - xh) / L;
  const Section<T> c = section_at(a, s);
  const T up = positive((z - c.core) / (c.top - c.core));     // 0 below the core, 1 at the top
  const T down = positive((c.core - z) / (c.core - c.bottom));  // 0 above the core, 1 at the bottom
  // At most 1 on the surface; capped for the lean, tuck and taper so that far outside the field
  // stays defined (and positive: there the top or bottom blend alone exceeds 1).
  const T up1 = up > 1 ? T(1) : up, down1 = down > 1 ? T(1) : down;
  const T sigma = 0.5 + 0.5 * tanh((y - c.centre_y) / 8.0);    // medial half: 1
  const T width = c.lateral + (c.medial - c.lateral) * sigma;
  const T taper = 0.12 + 0.28 * (1.0 - smooth((s - 0.25) / 0.3));  // the cone narrows upwards
  const T across = (y - c.centre_y) / (width * (1.0 - taper * up1 * up1));
  const T q = 3.0 + 2.0 * (1.0 - smooth((s - 0.2) / 0.3));  // 5: the cone's flat top, 3: the instep
  const T r_up = pow(pow(abs(across), q) + pow(up, q), 1.0 / q);
  // The ends: the heel's back leans forward above the core and tucks in under it (the heel
  // curve); the toe's nose rounds off above and below.
  const double xm = xh + kMiddle * L;
  T along, wall;
  if (value(x) > xm) {
    const T tip = (xh + L) - 4.0 * down1 * down1 - 14.0 * up1 * up1;
    const double cap = xh + kToeCap * L;
    along = positive((x - cap) / (tip - cap));
    const double e = kToeEnd;
    wall = pow(pow(r_up, e) + pow(along, e), 1.0 / e);
  } else {
    const T back = xh + 12.0 * up1 * up1 + 5.0 * down1 * down1;
    along = (xm - x) / (xm - back);
    const double e = kHeelEnd;
    wall = pow(pow(r_up, e) + pow(along, e), 1.0 / e);
  }
  const double pf = a.feather_sharpness;
  return pow(pow(wall, pf) + pow(down, pf), 1.0 / pf) - 1.0;
}

Jet field_jet(const ShoeLast& last, const Vec3d& p) {
  const double m = last.medial_sign();
  const Jet x(p.x(), Vec3d::UnitX()), y(m * p.y(), Vec3d(0, m, 0)), z(p.z(), Vec3d::UnitZ());
  return last_field(last.shape(), x, y, z);
}

// The field and its derivative along d at c + t d.
RayJet field_along(const ShoeLast& last, const Vec3d& c, const Vec3d& d, double t) {
  const double m = last.medial_sign();
  const RayJet x(c.x() + t * d.x(), d.x()), y(m * (c.y() + t * d.y()), m * d.y()), z(c.z() + t * d.z(), d.z());
  return last_field(last.shape(), x, y, z);
}

void require(bool ok, const char* member, double value, const char* need) {
  if (ok) return;
  std::ostringstream msg;
  msg << "ShoeLastShape: " << member << "=" << value << " " << need;
  throw Error(msg.str());
}

}  // namespace

void validate(const ShoeLastShape& a) {
  auto finite_positive = [](double v) { return std::isfinite(v) && v > 0; };
  require(finite_positive(a.length), "length", a.length, "must be positive");
  require(std::isfinite(a.heel_back), "heel_back", a.heel_back, "must be finite");
  require(std::isfinite(a.ground), "ground", a.ground, "must be finite");
  require(finite_positive(a.ball_width) && a.ball_width >= a.length / 4 && a.ball_width <= a.length / 2, "ball_width",
          a.ball_width, "must be positive, between length / 4 and length / 2 (a last's proportions)");
  require(a.cone_height <= 0.6 * a.length, "cone_height", a.cone_height, "must be at most 0.6 x length");
  require(finite_positive(a.heel_width) && a.heel_width <= a.ball_width, "heel_width", a.heel_width,
          "must be positive and at most ball_width");
  require(std::isfinite(a.heel_height) && a.heel_height >= 0, "heel_height", a.heel_height, "must be >= 0");
  require(std::isfinite(a.toe_spring) && a.toe_spring >= 0, "toe_spring", a.toe_spring, "must be >= 0");
  require(finite_positive(a.toe_height), "toe_height", a.toe_height, "must be positive");
  require(std::isfinite(a.ball_height) && a.ball_height > a.toe_spring + a.toe_height, "ball_height", a.ball_height,
          "must exceed toe_spring + toe_height");
  require(std::isfinite(a.instep_height) && a.instep_height > a.ball_height, "instep_height", a.instep_height,
          "must exceed ball_height");
  require(std::isfinite(a.cone_height) && a.cone_height > a.instep_height, "cone_height", a.cone_height,
          "must exceed instep_height");
  require(a.heel_height < 0.5 * a.instep_height, "heel_height", a.heel_height, "must be below instep_height / 2");
  require(a.ball_position >= 0.55 && a.ball_position <= 0.8, "ball_position", a.ball_position,
          "must be in [0.55, 0.8]");
  require(a.feather_sharpness >= 4 && a.feather_sharpness <= 40, "feather_sharpness", a.feather_sharpness,
          "must be in [4, 40]");
}

ShoeLast::ShoeLast(const ShoeLastShape& shape) : shape_(shape) {
  validate(shape_);
  // Inside, a little behind the middle of the length and at a third of the instep's height: every
  // ray from here leaves the surface once (tests check d . n > 0 over the samples).
  const double x = shape_.heel_back + 0.42 * shape_.length;
  const LastSection s = section(x);
  centre = Vec3d(x, medial_sign() * s.centre_y, s.bottom + 0.45 * (s.top - s.bottom));
  guess_.resize((kGuessBands + 1) * (kGuessSectors + 1));
  for (int i = 0; i <= kGuessBands; ++i)
    for (int j = 0; j <= kGuessSectors; ++j) {
      const double z = -1 + 2.0 * i / kGuessBands, phi = 2 * M_PI * j / kGuessSectors, rho = std::sqrt(1 - z * z);
      guess_[i * (kGuessSectors + 1) + j] =
          radius_from(Vec3d(rho * std::cos(phi), rho * std::sin(phi), z), 0.3 * shape_.length);
    }
}

double ShoeLast::guess(const Vec3d& d) const {
  // Bilinear in (z, phi) between the grid's nodes: within a millimetre or two of r.
  const double fz = std::clamp((d.z() + 1) * 0.5 * kGuessBands, 0.0, kGuessBands - 1e-9);
  double phi = std::atan2(d.y(), d.x());
  if (phi < 0) phi += 2 * M_PI;
  const double fp = std::clamp(phi / (2 * M_PI) * kGuessSectors, 0.0, kGuessSectors - 1e-9);
  const int i = static_cast<int>(fz), j = static_cast<int>(fp);
  const double a = fz - i, b = fp - j;
  const double* row0 = &guess_[i * (kGuessSectors + 1) + j];
  const double* row1 = row0 + (kGuessSectors + 1);
  return (1 - a) * ((1 - b) * row0[0] + b * row0[1]) + a * ((1 - b) * row1[0] + b * row1[1]);
}

LastSection ShoeLast::section(double x) const {
  const Section<double> c = section_at(shape_, (x - shape_.heel_back) / shape_.length);
  LastSection out;
  out.bottom = c.bottom;
  out.top = c.top;
  out.core = c.core;
  out.centre_y = medial_sign() * c.centre_y;
  out.medial = c.medial;
  out.lateral = c.lateral;
  return out;
}

double ShoeLast::field(const Vec3d& p) const {
  return last_field(shape_, p.x(), medial_sign() * p.y(), p.z());
}

Vec3d ShoeLast::field_gradient(const Vec3d& p) const { return field_jet(*this, p).g; }

double ShoeLast::radius(const Vec3d& d) const { return radius_from(d, guess(d)); }

double ShoeLast::radius_from(const Vec3d& d, double start) const {
  // Bracket [lo, hi] with field(lo) < 0 < field(hi); Newton steps that leave it are bisections.
  double lo = 0, hi = 2 * shape_.length;
  double t = start;
  for (int iter = 0; iter < 100; ++iter) {
    const RayJet f = field_along(*this, centre, d, t);
    if (f.v < 0) lo = t;
    else hi = t;
    const double slope = f.g;
    double next = slope > 0 ? t - f.v / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - t) <= 1e-13 * t || hi - lo <= 1e-13 * hi) return next;
    t = next;
  }
  return t;
}

Vec3d ShoeLast::radius_gradient(const Vec3d& d) const {
  // f(c + r d) = 0 for all d: grad f . (d dr + r dd) = 0, so dr/dd = -r grad f / (grad f . d).
  const double r = radius(d);
  const Vec3d g = field_gradient(centre + r * d);
  return (-r / g.dot(d)) * g;
}

Vec3d ShoeLast::direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

Vec3d ShoeLast::normal(const Vec3d& d) const { return normal_at(point(d)); }

Vec3d ShoeLast::normal_at(const Vec3d& p) const { return field_gradient(p).normalized(); }

double ShoeLast::implicit(const Vec3d& p) const {
  const Vec3d w = p - centre;
  const double len = w.norm();
  if (len == 0) return -radius(Vec3d::UnitZ());
  return len - radius(w / len);
}

std::optional<Vec3d> ShoeLast::exit_point(const Vec3d& inside, const Vec3d& direction) const {
  if (!(field(inside) < 0) || !(direction.norm() > 0)) return std::nullopt;
  const Vec3d d = direction.normalized();
  // March out in 1 mm steps to the first sign change (the bottom's arch can be crossed twice by a
  // ray from elsewhere), then bisect.
  double lo = 0, hi = 0;
  for (;;) {
    hi = lo + 1.0;
    if (field(inside + hi * d) >= 0) break;
    lo = hi;
    if (lo > 4 * shape_.length) return std::nullopt;
  }
  while (hi - lo > 1e-10) {
    const double mid = 0.5 * (lo + hi);
    (field(inside + mid * d) < 0 ? lo : hi) = mid;
  }
  return inside + hi * d;
}

double ShoeLast::area_element(const Vec3d& d) const {
  const double r = radius(d);
  const Vec3d g = field_gradient(centre + r * d);
  return r * r * g.norm() / g.dot(d);
}

Box3d ShoeLast::bounding_box() const {
  Box3d box;
  const int nt = 90, np = 180;
  for (int axis = 0; axis < 3; ++axis)
    for (int sense = -1; sense <= 1; sense += 2) {
      double bt = 0, bp = 0, best = -1e300;
      for (int i = 0; i <= nt; ++i)
        for (int j = 0; j < np; ++j) {
          const double t = M_PI * i / nt, ph = 2 * M_PI * j / np;
          const double val = sense * point(t, ph)[axis];
          if (val > best) best = val, bt = t, bp = ph;
        }
      double h = M_PI / nt;
      for (int iter = 0; iter < 400 && h > 1e-10; ++iter) {
        double nt2 = bt, np2 = bp, nb = best;
        for (int b = -1; b <= 1; ++b)
          for (int a = -1; a <= 1; ++a) {
            const double t = std::clamp(bt + h * a, 0.0, M_PI), ph = bp + h * b;
            const double val = sense * point(t, ph)[axis];
            if (val > nb) nb = val, nt2 = t, np2 = ph;
          }
        if (nt2 == bt && np2 == bp) h *= 0.5;
        bt = nt2, bp = np2, best = nb;
      }
      if (sense < 0) box.min[axis] = -best;
      else box.max[axis] = best;
    }
  return box;
}

double ShoeLast::area() const {
  // Midpoint rule in (theta, phi); the featherline's sharp blend needs the fine grid.
  const int nt = 400, np = 800;
  double total = 0;
#pragma omp parallel for reduction(+ : total)
  for (int i = 0; i < nt; ++i) {
    const double t = M_PI * (i + 0.5) / nt;
    for (int j = 0; j < np; ++j) total += area_element(direction(t, 2 * M_PI * (j + 0.5) / np)) * std::sin(t);
  }
  return total * (M_PI / nt) * (2 * M_PI / np);
}

const ShoeLast& shoe_last() {
  static const ShoeLast last;
  return last;
}

DirectionProposal shoe_last_proposal(const ShoeLast& last) {
  // The default cells with a wider margin: the area element turns fast across the featherline's
  // rounding (at 1.4 the largest ratio of area element to bound seen is 0.85; 64% are accepted).
  return DirectionProposal([&last](const Vec3d& d) { return last.area_element(d); }, 64, 128, 1.4);
}

Cloud sample_shoe_last(const ShoeLast& last, const SampleOptions& options) {
  const char* fn = "sample_shoe_last";
  validate(options, fn);
  const DirectionProposal proposal = shoe_last_proposal(last);
  return sample_surface(options, fn, [&last, &proposal](Rng& rng) {
    for (;;) {
      double bound = 0;
      const Vec3d d = proposal.propose(rng, bound);
      const double r = last.radius(d);
      const Vec3d g = last.field_gradient(last.centre + r * d);
      const double gn = g.norm();
      if (rng.uniform() * bound >= r * r * gn / g.dot(d)) continue;
      SurfaceSample s;
      s.point = last.centre + r * d;
      s.normal = g / gn;
      return s;
    }
  });
}

Cloud sample_shoe_last(const SampleOptions& options) { return sample_shoe_last(shoe_last(), options); }

}  // namespace cloudcurves::sample
