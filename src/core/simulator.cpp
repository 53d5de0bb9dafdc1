// Ray casting of analytic scenes along a scan pattern, with Livox-like noise, no-returns and ground truth.
//
// The intersections are hand-written (a few lines per primitive): PCL, OpenCV and Eigen offer
// no ray caster for analytic shapes, and a mesh ray caster would be far slower than a bounding
// sphere test followed by one closed-form solve per primitive.
#include "livox_surveillance/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "splitmix64.h"

namespace livox_surveillance
{
namespace
{
constexpr double kNoHit = std::numeric_limits<double>::infinity();

// SplitMix64: a counter-based stream, so point i's random numbers depend only on (seed, i).
using sim_random::mix;

class Stream
{
public:
  explicit Stream(uint64_t key) : state_(key) {}
  double uniform()  // in (0, 1)
  {
    state_ = mix(state_);
    return sim_random::unitInterval(state_);
  }
  double normal()
  {
    if (has_spare_)
    {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    const double a = 2.0 * M_PI * uniform();
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

private:
  uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Nearest entry of a ray (origin o, unit direction d, both in the part's frame) into a part,
// beyond t_min and before t_best; writes the part-frame normal.
double intersect(const Part& part, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_best,
                 Eigen::Vector3d* n)
{
  constexpr double kEps = 1e-6;
  const Eigen::Vector3d& s = part.size;
  switch (part.shape)
  {
    case Shape::kPlane:
    {
      if (std::abs(d.z()) < 1e-12)
        return kNoHit;
      const double t = -o.z() / d.z();
      if (t <= kEps || t >= t_best)
        return kNoHit;
      const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
      if (std::abs(x) > 0.5 * s.x() || std::abs(y) > 0.5 * s.y())
        return kNoHit;
      *n = Eigen::Vector3d::UnitZ();
      return t;
    }
    case Shape::kBox:
    {
      double t0 = -kNoHit, t1 = kNoHit;
      int axis = 0;
      for (int k = 0; k < 3; ++k)
      {
        const double h = 0.5 * s[k];
        if (std::abs(d[k]) < 1e-12)
        {
          if (std::abs(o[k]) > h)
            return kNoHit;
          continue;
        }
        double a = (-h - o[k]) / d[k], b = (h - o[k]) / d[k];
        if (a > b)
          std::swap(a, b);
        if (a > t0)
        {
          t0 = a;
          axis = k;
        }
        t1 = std::min(t1, b);
        if (t0 > t1)
          return kNoHit;
      }
      if (t0 <= kEps || t0 >= t_best)
        return kNoHit;  // the sensor inside a box sees nothing of it
      *n = Eigen::Vector3d::Zero();
      (*n)[axis] = 1.0;
      return t0;
    }
    case Shape::kCylinder:
    {
      const double r = s.x(), h = 0.5 * s.z();
      double best = kNoHit;
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-12)
      {
        const double b = o.x() * d.x() + o.y() * d.y();
        const double c = o.x() * o.x() + o.y() * o.y() - r * r;
        const double disc = b * b - a * c;
        if (disc >= 0.0)
        {
          const double t = (-b - std::sqrt(disc)) / a;
          const double z = o.z() + t * d.z();
          if (t > kEps && t < t_best && std::abs(z) <= h)
          {
            best = t;
            *n = Eigen::Vector3d(o.x() + t * d.x(), o.y() + t * d.y(), 0.0);
          }
        }
      }
      if (std::abs(d.z()) > 1e-12)
      {
        const double cap = o.z() > 0 ? h : -h;  // the cap facing the origin
        const double t = (cap - o.z()) / d.z();
        if (t > kEps && t < std::min(best, t_best))
        {
          const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
          if (x * x + y * y <= r * r)
          {
            best = t;
            *n = Eigen::Vector3d::UnitZ();
          }
        }
      }
      return best < t_best ? best : kNoHit;
    }
    case Shape::kSphere:
    case Shape::kEllipsoid:
    {
      // Scale to a unit sphere: t is the same parameter along the scaled ray.
      const Eigen::Vector3d os = o.cwiseQuotient(s), ds = d.cwiseQuotient(s);
      const double a = ds.squaredNorm(), b = os.dot(ds), c = os.squaredNorm() - 1.0;
      const double disc = b * b - a * c;
      if (disc < 0.0)
        return kNoHit;
      const double t = (-b - std::sqrt(disc)) / a;
      if (t <= kEps || t >= t_best)
        return kNoHit;
      *n = (o + t * d).cwiseQuotient(s.cwiseProduct(s));
      return t;
    }
  }
  return kNoHit;
}
}  // namespace

struct Simulator::PartState
{
  const Part* part;
  Eigen::Matrix3d world_to_part;
  Eigen::Vector3d origin;  // the sensor origin in the part's frame
  bool leafy;              // rays may pass through gaps or stop inside (a canopy in motion)
};

struct Simulator::ObjectState
{
  int index;
  Eigen::Vector3d centre;  // of the bounding sphere, world
  double radius;
  std::vector<PartState> parts;
};

std::string SimulatorOptions::validate() const
{
  std::ostringstream err;
  if (!std::isfinite(range_noise) || range_noise < 0.0 || range_noise > 1.0)
    err << "range_noise must be in [0, 1] m, got " << range_noise;
  else if (!std::isfinite(angular_jitter) || angular_jitter < 0.0 || angular_jitter > 0.01)
    err << "angular_jitter must be in [0, 0.01] rad, got " << angular_jitter;
  else if (!std::isfinite(max_range_at_10) || max_range_at_10 <= 0.0 || max_range_at_10 > 2000.0)
    err << "max_range_at_10 must be in (0, 2000] m, got " << max_range_at_10;
  else if (!std::isfinite(min_range) || min_range < 0.0 || min_range >= max_range_at_10)
    err << "min_range must be in [0, max_range_at_10), got " << min_range;
  else if (!std::isfinite(dropout) || dropout < 0.0 || dropout >= 1.0)
    err << "dropout must be in [0, 1), got " << dropout;
  else if (!std::isfinite(time_slice) || time_slice <= 0.0 || time_slice > 0.1)
    err << "time_slice must be in (0, 0.1] s, got " << time_slice;
  else if (!std::isfinite(knock_time) || knock_time > 1e9)
    err << "knock_time must be finite and at most 1e9 s (negative: no knock), got " << knock_time;
  else if (!std::isfinite(knock_yaw_deg) || std::abs(knock_yaw_deg) > 180.0)
    err << "knock_yaw_deg must be in [-180, 180], got " << knock_yaw_deg;
  return err.str();
}

Simulator::Simulator(Scene scene, ScanSource scan, const SimulatorOptions& options)
  : scene_(std::move(scene)), scan_(std::move(scan)), options_(options)
{
  const std::string err = options_.validate();
  if (!err.empty())
    throw std::invalid_argument("simulator options: " + err);
  const std::string werr = scene_.weather.validate();
  if (!werr.empty())
    throw std::invalid_argument("weather: " + werr);
  const Eigen::Isometry3d sensor = scene_.sensorPose();
  sensor_rotation_ = sensor.linear();
  sensor_origin_ = sensor.translation();
  slice_points_ = std::max<uint64_t>(1, static_cast<uint64_t>(options_.time_slice * scan_.pointRate()));
  knocked_rotation_ = sensorPoseAt(std::max(options_.knock_time, 0.0) + 1.0).linear();
  knock_index_ = options_.knock_time < 0.0 ? std::numeric_limits<uint64_t>::max()
                                            : firstIndexAt(static_cast<int64_t>(std::llround(options_.knock_time * 1e9)));
  // Each canopy sways with its own phases, fixed by the seed and its place in the scene.
  for (size_t i = 0; i < scene_.objects.size(); ++i)
    for (size_t j = 0; j < scene_.objects[i].parts.size(); ++j)
    {
      Stream s(mix(options_.seed ^ mix(0x5EED0000ull + i * 1000 + j)));
      sway_phase_.emplace_back(2 * M_PI * s.uniform(), 2 * M_PI * s.uniform());
      // Wind: every swaying canopy around the wind's amplitude and frequency, or its own sway
      // scaled; the stored amplitude is the gusts' peak (gustFactor() <= 1 scales it down between
      // gusts).
      Sway& sw = scene_.objects[i].parts[j].sway;
      const Wind& wind = scene_.weather.wind;
      if (wind.amplitude > 0.0 && sw.amplitude > 0.0)
      {
        sw.amplitude = wind.amplitude * (0.8 + 0.4 * s.uniform()) * (1.0 + wind.gust);
        sw.frequency = wind.frequency * (0.9 + 0.4 * s.uniform());
      }
      else if (wind.scale > 0.0 && sw.amplitude > 0.0)
      {
        sw.amplitude *= wind.scale * (1.0 + wind.gust);
        sw.frequency *= wind.frequency_scale;
      }
    }
}

int64_t Simulator::pointTimeNs(uint64_t index) const
{
  return static_cast<int64_t>(std::llround(static_cast<double>(index) * (1e9 / scan_.pointRate())));
}

uint64_t Simulator::firstIndexAt(int64_t t_ns) const
{
  if (t_ns <= 0)
    return 0;
  uint64_t i = static_cast<uint64_t>(std::ceil(static_cast<double>(t_ns) * scan_.pointRate() / 1e9));
  while (i > 0 && pointTimeNs(i - 1) >= t_ns)
    --i;
  while (pointTimeNs(i) < t_ns)
    ++i;
  return i;
}

Eigen::Isometry3d Simulator::sensorPoseAt(double t) const
{
  Eigen::Isometry3d pose = scene_.sensorPose();
  if (options_.knock_time >= 0.0 && t >= options_.knock_time)
    pose.linear() = Eigen::AngleAxisd(options_.knock_yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * pose.linear();
  return pose;
}

std::vector<ObjectPose> Simulator::poses(double t) const
{
  std::vector<ObjectPose> out;
  out.reserve(scene_.objects.size());
  for (const SceneObject& o : scene_.objects)
    out.push_back(objectPose(o, t));
  return out;
}

void Simulator::prepare(double t, bool background, std::vector<ObjectState>* states) const
{
  states->clear();
  size_t flat = 0;
  for (size_t i = 0; i < scene_.objects.size(); ++i)
  {
    const SceneObject& o = scene_.objects[i];
    if (background && o.dynamic)
    {
      flat += o.parts.size();
      continue;
    }
    const Eigen::Isometry3d T = objectPose(o, t).transform(o);
    ObjectState st;
    st.index = static_cast<int>(i);
    const Eigen::Matrix3d Rt = T.linear().transpose();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kNoHit), hi = -lo;
    for (const Part& p : o.parts)
    {
      const double r = p.boundingRadius();
      lo = lo.cwiseMin(p.offset - Eigen::Vector3d::Constant(r));
      hi = hi.cwiseMax(p.offset + Eigen::Vector3d::Constant(r));
    }
    // A sphere around the parts' bounding spheres: one test rejects most rays per object.
    const Eigen::Vector3d c_obj = 0.5 * (lo + hi);
    double radius = 0.0;
    for (const Part& p : o.parts)
      radius = std::max(radius, (p.offset - c_obj).norm() + p.boundingRadius());
    st.centre = T * c_obj;
    st.radius = radius;
    for (size_t j = 0; j < o.parts.size(); ++j, ++flat)
    {
      const Part& p = o.parts[j];
      Eigen::Vector3d offset = p.offset;
      const bool swaying = !background && p.sway.active();
      if (swaying && p.sway.amplitude > 0.0)
      {
        const double w = 2 * M_PI * p.sway.frequency * t;
        const Eigen::Vector2d& ph = sway_phase_[flat];
        offset += p.sway.amplitude * gustFactor(scene_.weather.wind, t, ph.y()) * Eigen::Vector3d(std::sin(w + ph.x()), 0.5 * std::sin(1.37 * w + ph.y()), 0.0);
      }
      PartState ps;
      ps.part = &p;
      ps.world_to_part = p.rotation.transpose() * Rt;
      ps.origin = p.rotation.transpose() * (Rt * (sensor_origin_ - T.translation()) - offset);
      ps.leafy = swaying;
      st.parts.push_back(ps);
    }
    states->push_back(std::move(st));
  }
}

double Simulator::cast(const std::vector<ObjectState>& states, const Eigen::Vector3d& d, uint64_t rng, int* object,
                       double* reflectivity, double* cos_incidence) const
{
  double best = kNoHit;
  *object = -1;
  Stream leaves(rng);
  for (const ObjectState& st : states)
  {
    const Eigen::Vector3d oc = st.centre - sensor_origin_;
    const double b = oc.dot(d);
    if (b + st.radius < 0.0 || b - st.radius > best)
      continue;
    if (oc.squaredNorm() - b * b > st.radius * st.radius)
      continue;
    for (const PartState& ps : st.parts)
    {
      const Eigen::Vector3d dp = ps.world_to_part * d;
      Eigen::Vector3d n;
      double t = intersect(*ps.part, ps.origin, dp, best, &n);
      if (t == kNoHit)
        continue;
      if (ps.leafy)
      {
        // Gaps between leaves let the ray through to what is behind; otherwise it stops at a
        // leaf somewhere inside the canopy's shell.
        if (leaves.uniform() < ps.part->sway.porosity)
          continue;
        t += ps.part->sway.depth * leaves.uniform();
        if (t >= best)
          continue;
        n = -dp;  // leaves face every way: take the incidence as normal
      }
      best = t;
      *object = st.index;
      *reflectivity = ps.part->reflectivity;
      const double nn = n.norm();
      *cos_incidence = nn > 0.0 ? std::abs(n.dot(dp)) / nn : 1.0;
    }
  }
  return best;
}

void Simulator::simulate(uint64_t first, size_t count, std::vector<SimPoint>* out) const
{
  out->assign(count, SimPoint());
  std::vector<ObjectState> states;
  uint64_t slice = std::numeric_limits<uint64_t>::max();
  const double rate = scan_.pointRate();
  for (size_t k = 0; k < count; ++k)
  {
    const uint64_t index = first + k;
    // Poses are taken at the centre of each slice, and slices are aligned on absolute point
    // indices, so a point's pose never depends on where the caller's chunk began.
    if (index / slice_points_ != slice)
    {
      slice = index / slice_points_;
      prepare((static_cast<double>(slice * slice_points_) + 0.5 * slice_points_) / rate, false, &states);
    }
    shoot(states, index, &(*out)[k]);
  }
}

void Simulator::shoot(const std::vector<ObjectState>& states, uint64_t index, SimPoint* out) const
{
  SimPoint& p = *out;
  const Weather& weather = scene_.weather;
  // Dual return: both returns of a shot share its direction, noise and surface.
  const uint64_t shot = weather.dual_return ? index >> 1 : index;
  const int ret = weather.dual_return ? static_cast<int>(index & 1) + 1 : 0;
  float az = 0.f, el = 0.f;
  scan_.direction(shot, &az, &el, &p.line);
  Stream rng(mix(options_.seed * 0x2545F4914F6CDD1Dull + shot));
  const double a = az + options_.angular_jitter * rng.normal();
  const double e = el + options_.angular_jitter * rng.normal();
  const double ce = std::cos(e);
  const Eigen::Vector3d dir_s(ce * std::cos(a), ce * std::sin(a), std::sin(e));
  const Eigen::Vector3d dir_w = (index >= knock_index_ ? knocked_rotation_ : sensor_rotation_) * dir_s;
  int object = -1;
  double rho = 0.0, cosi = 1.0;
  const double r = cast(states, dir_w, mix(shot ^ mix(options_.seed + 0x1EAF1EAFull)), &object, &rho, &cosi);
  WeatherSample w;
  if (weather.noisy())
    w = sampleWeather(weather, sensor_origin_, dir_w, static_cast<double>(index) / scan_.pointRate(),
                      object >= 0 ? r : kNoHit, mix(shot ^ mix(options_.seed + 0x3EA7E3ull)));
  const uint8_t ret_bits = static_cast<uint8_t>(ret << kTagReturnShift);
  auto weatherReturn = [&]() {
    const double range = w.range + options_.range_noise * rng.normal();
    p.x = static_cast<float>(dir_s.x() * range);
    p.y = static_cast<float>(dir_s.y() * range);
    p.z = static_cast<float>(dir_s.z() * range);
    const double refl = 150.0 * w.reflectivity + 1.5 * rng.normal();
    p.reflectivity = static_cast<uint8_t>(std::clamp(std::lround(refl), 0L, 150L));
    p.tag = static_cast<uint8_t>(w.tag | ret_bits);
    p.label = 0;
    p.instance = kWeatherInstance;
    p.object = kWeatherObject;
  };
  // The first return is the weather's when there is one in front of the surface.
  if (w.range > 0.0 && ret != 2)
    return weatherReturn();
  bool surface = object >= 0 && r >= options_.min_range;
  // Returned energy falls with range squared and grows with reflectivity times cos(incidence),
  // so the detection range goes with the square root of the effective reflectivity; weather
  // attenuates it on the way there and back.
  const double effective = std::max(rho * cosi * w.transmission, 1e-4);
  const double max_range = options_.max_range_at_10 * std::sqrt(effective / 0.1);
  const double fade = surface ? (r - 0.9 * max_range) / (0.1 * max_range) : 0.0;  // detection probability ramps to 0
  if (surface && (r >= max_range || (fade > 0.0 && rng.uniform() < fade) || rng.uniform() < options_.dropout))
    surface = false;
  const double range = surface ? r + options_.range_noise * rng.normal() : 0.0;
  if (!surface || range <= options_.min_range)
  {
    if (w.range > 0.0)  // the second return of a lone drop is the drop again
      weatherReturn();
    return;
  }
  p.x = static_cast<float>(dir_s.x() * range);
  p.y = static_cast<float>(dir_s.y() * range);
  p.z = static_cast<float>(dir_s.z() * range);
  const SceneObject& o = scene_.objects[object];
  // Retro-reflective targets read on Livox's 151..255 scale, diffuse surfaces on 0..150.
  const double refl = (o.target ? 151.0 + 104.0 * rho : 150.0 * rho * (0.7 + 0.3 * cosi)) + 1.5 * rng.normal();
  p.reflectivity = static_cast<uint8_t>(std::clamp(std::lround(refl), o.target ? 151L : 0L, o.target ? 255L : 150L));
  p.tag = static_cast<uint8_t>((fade > 0.0 ? 0x08 : 0x00) | w.surface_tag | ret_bits);
  p.object = static_cast<int16_t>(object);
  p.label = o.dynamic ? 1 : 0;
  p.instance = static_cast<uint16_t>(o.instance);
}

double Simulator::backgroundRange(const Eigen::Vector3d& dir_sensor, int* hit) const
{
  std::vector<ObjectState> states;
  prepare(0.0, true, &states);
  const Eigen::Vector3d d = sensor_rotation_ * dir_sensor.normalized();
  int object = -1;
  double rho = 0, cosi = 1;
  const double r = cast(states, d, 0, &object, &rho, &cosi);
  if (hit)
    *hit = object;
  return object < 0 ? std::numeric_limits<double>::quiet_NaN() : r;
}

cv::Mat Simulator::backgroundImage(const LatticeSpec& lattice) const
{
  const std::string err = validateLattice(lattice);
  if (!err.empty())
    throw std::invalid_argument("background image lattice: " + err);
  const SphericalProjection proj(lattice);
  cv::Mat img(lattice.height, lattice.width, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  std::vector<ObjectState> states;
  prepare(0.0, true, &states);
  for (int row = 0; row < lattice.height; ++row)
    for (int col = 0; col < lattice.width; ++col)
    {
      const Eigen::Vector3d d = sensor_rotation_ * proj.pixelDirection(col, row);
      int object = -1;
      double rho = 0, cosi = 1;
      const double r = cast(states, d, 0, &object, &rho, &cosi);
      if (object < 0 || r < options_.min_range)
        continue;
      // Surfaces beyond the detection range are never seen: the true image holds no value there.
      if (r >= options_.max_range_at_10 * std::sqrt(std::max(rho * cosi, 1e-4) / 0.1))
        continue;
      img.at<float>(row, col) = static_cast<float>(r);
    }
  return img;
}

}  // namespace livox_surveillance
