// Scene files: YAML parsing with validation (file, key and line in every message), object paths, distances.
#include "livox_surveillance/scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace livox_surveillance
{
namespace
{
constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3d rpyMatrix(double roll, double pitch, double yaw)
{
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

/// Reads one YAML map with the file name, the key path and line numbers at hand for errors.
class Reader
{
public:
  Reader(const std::string& source, const YAML::Node& node, const std::string& path)
    : source_(source), node_(node), path_(path)
  {
    if (!node_.IsMap())
      fail("", "must be a map of keys");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what, const YAML::Node* at = nullptr) const
  {
    const YAML::Mark mark = at ? at->Mark() : node_.Mark();
    std::ostringstream msg;
    msg << source_;
    if (mark.line >= 0)
      msg << ":" << mark.line + 1;
    msg << ": ";
    const std::string full = key.empty() ? path_ : (path_.empty() ? key : path_ + "." + key);
    if (!full.empty())
      msg << "key '" << full << "': ";
    msg << what;
    throw SceneError(msg.str());
  }

  /// Fails at the line of the value of @p key.
  [[noreturn]] void failAt(const std::string& key, const std::string& what) const
  {
    const YAML::Node value = node_[key];
    fail(key, what, &value);
  }

  /// Refuses keys outside @p allowed, so that a typo is not silently ignored.
  void allowOnly(std::initializer_list<const char*> allowed) const
  {
    for (const auto& kv : node_)
    {
      const std::string key = kv.first.as<std::string>();
      if (std::none_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }))
      {
        std::string list;
        for (const char* a : allowed)
          list += std::string(list.empty() ? "" : ", ") + a;
        fail(key, "unknown key (allowed here: " + list + ")", &kv.first);
      }
    }
  }

  bool has(const std::string& key) const { return node_[key].IsDefined() && !node_[key].IsNull(); }

  YAML::Node need(const std::string& key) const
  {
    if (!has(key))
      fail(key, "missing");
    return node_[key];
  }

  double number(const std::string& key, double lo, double hi, const double* fallback = nullptr) const
  {
    if (!has(key))
    {
      if (fallback)
        return *fallback;
      fail(key, "missing");
    }
    const YAML::Node n = node_[key];
    return checkNumber(key, n, lo, hi);
  }

  double number(const std::string& key, double lo, double hi, double fallback) const
  {
    return number(key, lo, hi, &fallback);
  }

  double checkNumber(const std::string& key, const YAML::Node& n, double lo, double hi) const
  {
    double v = 0.0;
    try
    {
      if (!n.IsScalar())
        throw YAML::Exception(n.Mark(), "");
      v = n.as<double>();
    }
    catch (const YAML::Exception&)
    {
      fail(key, "must be a number", &n);
    }
    if (!std::isfinite(v) || v < lo || v > hi)
    {
      std::ostringstream msg;
      msg << "must be in [" << lo << ", " << hi << "], got " << v;
      if (v < 0 && lo >= 0)
        msg << " (negative)";
      fail(key, msg.str(), &n);
    }
    return v;
  }

  Eigen::Vector3d vector(const std::string& key, size_t n, double lo, double hi, const Eigen::Vector3d* fallback) const
  {
    if (!has(key))
    {
      if (fallback)
        return *fallback;
      fail(key, "missing");
    }
    const YAML::Node seq = node_[key];
    if (!seq.IsSequence() || seq.size() != n)
      fail(key, "must be a list of " + std::to_string(n) + " numbers", &seq);
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i)
      v[i] = checkNumber(key + "[" + std::to_string(i) + "]", seq[i], lo, hi);
    return v;
  }

  Eigen::Vector3d vector(const std::string& key, size_t n, double lo, double hi, const Eigen::Vector3d& fb) const
  {
    return vector(key, n, lo, hi, &fb);
  }

  std::string text(const std::string& key, const std::string* fallback = nullptr) const
  {
    if (!has(key))
    {
      if (fallback)
        return *fallback;
      fail(key, "missing");
    }
    const YAML::Node n = node_[key];
    if (!n.IsScalar())
      fail(key, "must be a string", &n);
    return n.as<std::string>();
  }

  bool flag(const std::string& key, bool fallback) const
  {
    if (!has(key))
      return fallback;
    const YAML::Node n = node_[key];
    try
    {
      return n.as<bool>();
    }
    catch (const YAML::Exception&)
    {
      fail(key, "must be true or false", &n);
    }
  }

  Reader child(const std::string& key) const { return Reader(source_, need(key), sub(key)); }
  Reader child(const YAML::Node& n, const std::string& name) const { return Reader(source_, n, sub(name)); }
  std::string sub(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& source() const { return source_; }
  const YAML::Node& node() const { return node_; }

private:
  std::string source_;
  YAML::Node node_;
  std::string path_;
};

constexpr double kBig = 1e5;  // m: no scene is larger; catches unit mistakes (mm for m)

Eigen::Vector3d rpyDeg(const Reader& r)
{
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  return r.vector("rpy_deg", 3, -360.0, 360.0, zero) * kDeg;
}

Part readPart(const Reader& r, double default_reflectivity, bool has_default, bool check_keys = true)
{
  if (check_keys)
    r.allowOnly({"shape", "size", "radius", "height", "radii", "offset", "rpy_deg", "reflectivity", "sway"});
  Part p;
  const std::string shape = r.text("shape");
  const double tiny = 1e-3;
  if (shape == "plane")
  {
    p.shape = Shape::kPlane;
    const Eigen::Vector3d s = r.vector("size", 2, tiny, kBig, nullptr);
    p.size = Eigen::Vector3d(s.x(), s.y(), 0.0);
  }
  else if (shape == "box")
  {
    p.shape = Shape::kBox;
    p.size = r.vector("size", 3, tiny, kBig, nullptr);
  }
  else if (shape == "cylinder")
  {
    p.shape = Shape::kCylinder;
    const double radius = r.number("radius", tiny, kBig);
    p.size = Eigen::Vector3d(radius, radius, r.number("height", tiny, kBig));
  }
  else if (shape == "sphere")
  {
    p.shape = Shape::kSphere;
    p.size = Eigen::Vector3d::Constant(r.number("radius", tiny, kBig));
  }
  else if (shape == "ellipsoid")
  {
    p.shape = Shape::kEllipsoid;
    p.size = r.vector("radii", 3, tiny, kBig, nullptr);
  }
  else
    r.failAt("shape", "unknown primitive '" + shape + "' (known: plane, box, cylinder, sphere, ellipsoid)");
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  p.offset = check_keys ? r.vector("offset", 3, -kBig, kBig, zero) : zero;
  // A single-primitive object's rpy_deg turns the object, not the part.
  const Eigen::Vector3d rpy = check_keys ? rpyDeg(r) : Eigen::Vector3d::Zero();
  p.rotation = rpyMatrix(rpy.x(), rpy.y(), rpy.z());
  p.reflectivity = r.number("reflectivity", 0.0, 1.0, has_default ? &default_reflectivity : nullptr);
  if (r.has("sway"))
  {
    const Reader s = r.child("sway");
    s.allowOnly({"amplitude", "frequency", "porosity", "depth"});
    p.sway.amplitude = s.number("amplitude", 0.0, 10.0);
    p.sway.frequency = s.number("frequency", 0.0, 20.0);
    p.sway.porosity = s.number("porosity", 0.0, 0.95, 0.0);
    p.sway.depth = s.number("depth", 0.0, p.size.minCoeff(), 0.0);
  }
  return p;
}

SceneObject readObject(const Reader& r)
{
  r.allowOnly({"name", "dynamic", "position", "rpy_deg", "reflectivity", "parts", "path", "shape", "size", "radius",
               "height", "radii", "sway", "target"});
  SceneObject o;
  o.name = r.text("name");
  o.line = r.node().Mark().line + 1;
  o.dynamic = r.flag("dynamic", false);
  const Eigen::Vector3d rpy = rpyDeg(r);
  o.roll = rpy.x();
  o.pitch = rpy.y();
  o.yaw = rpy.z();
  const bool has_refl = r.has("reflectivity");
  const double refl = has_refl ? r.number("reflectivity", 0.0, 1.0) : 0.0;
  if (r.has("parts"))
  {
    if (r.has("shape"))
      r.fail("shape", "give either 'shape' (one primitive) or 'parts' (a list), not both");
    const YAML::Node parts = r.need("parts");
    if (!parts.IsSequence() || parts.size() == 0)
      r.fail("parts", "must be a non-empty list of primitives", &parts);
    for (size_t i = 0; i < parts.size(); ++i)
    {
      const Reader pr = r.child(parts[i], "parts[" + std::to_string(i) + "]");
      o.parts.push_back(readPart(pr, refl, has_refl));
    }
  }
  else
  {
    if (!r.has("shape"))
      r.fail("shape", "missing (each object needs 'shape' or 'parts')");
    // The object itself is its single primitive; its keys were checked above.
    o.parts.push_back(readPart(r, refl, has_refl, false));
  }
  if (r.has("path"))
  {
    const Reader pr = r.child("path");
    pr.allowOnly({"waypoints", "speed", "loop", "start_time"});
    const double speed = pr.number("speed", 0.01, 100.0, 1.0);
    o.loop = pr.flag("loop", false);
    o.start_time = pr.number("start_time", 0.0, 1e6, 0.0);
    const YAML::Node wps = pr.need("waypoints");
    if (!wps.IsSequence() || wps.size() < 2)
      pr.fail("waypoints", "must be a list of at least two waypoints", &wps);
    for (size_t i = 0; i < wps.size(); ++i)
    {
      const Reader wr = pr.child(wps[i], "waypoints[" + std::to_string(i) + "]");
      wr.allowOnly({"position", "speed", "pause"});
      Waypoint w;
      w.position = wr.vector("position", 3, -kBig, kBig, nullptr);
      w.speed = wr.number("speed", 0.01, 100.0, speed);
      w.pause = wr.number("pause", 0.0, 1e6, 0.0);
      o.path.push_back(w);
    }
    if (!o.dynamic)
      pr.fail("", "only dynamic objects (dynamic: true) may have a path");
    o.position = o.path.front().position;
  }
  else
    o.position = r.vector("position", 3, -kBig, kBig, nullptr);
  o.target = r.flag("target", false);
  if (o.target && (o.dynamic || o.parts.size() != 1))
    r.fail("target", "a calibration target must be static and a single primitive (its centre is the correspondence)");
  if (o.dynamic)
    for (size_t i = 0; i < o.parts.size(); ++i)
      if (o.parts[i].sway.active())
        r.fail("parts", "a dynamic object cannot sway (sway is for vegetation, which is background)");
  return o;
}

// Frame of one leg of a path: where it starts, how long it takes and what happens in it.
struct Leg
{
  double t0, t1;
  Eigen::Vector3d from, to;
  bool moving;
};

std::vector<Leg> legsOf(const SceneObject& o)
{
  std::vector<Leg> legs;
  double t = o.start_time;
  const size_t n = o.path.size();
  const size_t moves = o.loop ? n : n - 1;
  for (size_t i = 0; i < moves; ++i)
  {
    const Waypoint& a = o.path[i];
    const Waypoint& b = o.path[(i + 1) % n];
    if (a.pause > 0.0)
    {
      legs.push_back(Leg{t, t + a.pause, a.position, a.position, false});
      t += a.pause;
    }
    const double d = (b.position - a.position).norm();
    const double dt = d / a.speed;
    legs.push_back(Leg{t, t + dt, a.position, b.position, true});
    t += dt;
  }
  if (!o.loop && o.path.back().pause > 0.0)
    legs.push_back(Leg{t, t + o.path.back().pause, o.path.back().position, o.path.back().position, false});
  return legs;
}

double headingOf(const Leg& leg)
{
  const Eigen::Vector3d d = leg.to - leg.from;
  return std::atan2(d.y(), d.x());
}
}  // namespace

const char* shapeName(Shape s)
{
  switch (s)
  {
    case Shape::kPlane: return "plane";
    case Shape::kBox: return "box";
    case Shape::kCylinder: return "cylinder";
    case Shape::kSphere: return "sphere";
    case Shape::kEllipsoid: return "ellipsoid";
  }
  return "?";
}

double Part::boundingRadius() const
{
  double r = 0.0;
  switch (shape)
  {
    case Shape::kPlane: r = 0.5 * std::hypot(size.x(), size.y()); break;
    case Shape::kBox: r = 0.5 * size.norm(); break;
    case Shape::kCylinder: r = std::hypot(size.x(), 0.5 * size.z()); break;
    case Shape::kSphere: r = size.x(); break;
    case Shape::kEllipsoid: r = size.maxCoeff(); break;
  }
  return r + 1.5 * sway.amplitude;  // the sway's two oscillations peak at 1.37x amplitude together
}

Eigen::Isometry3d ObjectPose::transform(const SceneObject& object) const
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = position;
  T.linear() = rpyMatrix(object.roll, object.pitch, yaw);
  return T;
}

Eigen::Isometry3d Scene::sensorPose() const
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = sensor_position;
  T.linear() = rpyMatrix(sensor_roll, sensor_pitch, sensor_yaw);
  return T;
}

int Scene::dynamicCount() const
{
  return static_cast<int>(std::count_if(objects.begin(), objects.end(), [](const SceneObject& o) { return o.dynamic; }));
}

namespace
{
// The camera: given, or beside the sensor looking the same way (a CCTV camera on the same mount).
void readCamera(const Reader& r, Scene* scene)
{
  SceneCamera& c = scene->camera;
  const Eigen::Isometry3d sensor = scene->sensorPose();
  c.position = sensor * Eigen::Vector3d(0.0, 0.3, -0.15);
  c.roll = scene->sensor_roll;
  c.pitch = scene->sensor_pitch + 2.0 * kDeg;
  c.yaw = scene->sensor_yaw + 3.0 * kDeg;
  if (!r.has("camera"))
    return;
  const Reader cr = r.child("camera");
  cr.allowOnly({"position", "rpy_deg", "size", "focal", "principal", "distortion"});
  c.given = true;
  c.position = cr.vector("position", 3, -kBig, kBig, c.position);
  if (cr.has("rpy_deg"))
  {
    const Eigen::Vector3d rpy = rpyDeg(cr);
    c.roll = rpy.x();
    c.pitch = rpy.y();
    c.yaw = rpy.z();
  }
  const Eigen::Vector3d size = cr.vector("size", 2, 16, 10000, Eigen::Vector3d(c.width, c.height, 0));
  if (size.x() != std::floor(size.x()) || size.y() != std::floor(size.y()))
    cr.failAt("size", "must be whole pixels");
  c.width = static_cast<int>(size.x());
  c.height = static_cast<int>(size.y());
  const Eigen::Vector3d f = cr.vector("focal", 2, 1.0, 1e5, Eigen::Vector3d(c.fx, c.fy, 0));
  c.fx = f.x();
  c.fy = f.y();
  const Eigen::Vector3d pp = cr.vector("principal", 2, 0.0, 10000, Eigen::Vector3d(0.5 * c.width, 0.5 * c.height, 0));
  c.cx = pp.x();
  c.cy = pp.y();
  if (c.cx > c.width || c.cy > c.height)
    cr.failAt("principal", "must lie inside the image");
  if (cr.has("distortion"))
  {
    const YAML::Node d = cr.need("distortion");
    if (!d.IsSequence() || d.size() != 5)
      cr.fail("distortion", "must be a list of 5 numbers: k1 k2 p1 p2 k3 (OpenCV's order)", &d);
    c.distortion.clear();
    for (size_t i = 0; i < 5; ++i)
      c.distortion.push_back(cr.checkNumber("distortion[" + std::to_string(i) + "]", d[i], -10.0, 10.0));
  }
}

// The site frame and the survey scanner: given, or a scanner beside the sensor turned 35 deg.
void readReference(const Reader& r, Scene* scene)
{
  SceneReference& s = scene->reference;
  const Eigen::Isometry3d sensor = scene->sensorPose();
  s.survey_position = sensor * Eigen::Vector3d(0.0, -0.5, 0.0);
  s.survey_roll = scene->sensor_roll;
  s.survey_pitch = scene->sensor_pitch;
  s.survey_yaw = scene->sensor_yaw + 35.0 * kDeg;
  if (!r.has("reference"))
    return;
  const Reader rr = r.child("reference");
  rr.allowOnly({"site_origin", "site_yaw_deg", "survey_position", "survey_rpy_deg", "fov_deg", "step_deg"});
  s.given = true;
  s.site_origin = rr.vector("site_origin", 3, -kBig, kBig, s.site_origin);
  s.site_yaw = rr.number("site_yaw_deg", -360.0, 360.0, s.site_yaw / kDeg) * kDeg;
  s.survey_position = rr.vector("survey_position", 3, -kBig, kBig, s.survey_position);
  if (rr.has("survey_rpy_deg"))
  {
    const Eigen::Vector3d rpy = rr.vector("survey_rpy_deg", 3, -360.0, 360.0, nullptr) * kDeg;
    s.survey_roll = rpy.x();
    s.survey_pitch = rpy.y();
    s.survey_yaw = rpy.z();
  }
  const Eigen::Vector3d fov = rr.vector("fov_deg", 2, 1.0, 179.0, Eigen::Vector3d(s.fov_azimuth_deg, s.fov_elevation_deg, 0));
  s.fov_azimuth_deg = fov.x();
  s.fov_elevation_deg = fov.y();
  s.step_deg = rr.number("step_deg", 0.01, 5.0, s.step_deg);
}
}  // namespace

// The `weather:` block (sim_weather.h); every key optional, unknown keys refused.
static Weather readWeather(const Reader& r)
{
  r.allowOnly({"rain", "snow", "fog", "dust", "wind", "flagged", "false_flags", "dual_return"});
  Weather w;
  for (const char* kind : {"rain", "snow"})
  {
    if (!r.has(kind))
      continue;
    if (r.has("rain") && r.has("snow"))
      r.fail("snow", "give either 'rain' or 'snow', not both");
    const Reader p = r.child(kind);
    p.allowOnly({"rate_mm_h", "share", "min_range", "max_range"});
    w.precipitation.snow = std::string(kind) == "snow";
    w.precipitation.rate_mm_h = p.number("rate_mm_h", 0.0, 500.0, 0.0);
    w.precipitation.share = p.number("share", 0.0, 0.9, -1.0);
    if (p.has("rate_mm_h") == p.has("share"))
      p.fail("", "give exactly one of 'rate_mm_h' and 'share'");
    w.precipitation.min_range = p.number("min_range", 0.0, 1000.0, w.precipitation.min_range);
    w.precipitation.max_range = p.number("max_range", w.precipitation.min_range, 1000.0, w.precipitation.max_range);
  }
  if (r.has("fog"))
  {
    const Reader f = r.child("fog");
    f.allowOnly({"visibility", "share", "mean_range", "start"});
    w.fog.visibility = f.number("visibility", 1.0, 1e6);
    w.fog.share = f.number("share", 0.0, 0.9, -1.0);
    w.fog.mean_range = f.number("mean_range", 0.01, 100.0, w.fog.mean_range);
    w.fog.start = f.number("start", 0.0, 1e9, 0.0);
  }
  if (r.has("dust"))
  {
    const Reader d = r.child("dust");
    d.allowOnly({"centre", "drift", "radius", "density", "start", "duration"});
    w.dust.centre = d.vector("centre", 3, -kBig, kBig, nullptr);
    w.dust.drift = d.vector("drift", 3, -100.0, 100.0, Eigen::Vector3d::Zero());
    w.dust.radius = d.number("radius", 0.01, 1000.0);
    w.dust.density = d.number("density", 0.0, 100.0, w.dust.density);
    w.dust.start = d.number("start", 0.0, 1e9, 0.0);
    w.dust.duration = d.number("duration", 0.0, 1e9, w.dust.duration);
  }
  if (r.has("wind"))
  {
    const Reader d = r.child("wind");
    d.allowOnly({"amplitude", "frequency", "scale", "frequency_scale", "gust", "gust_period"});
    if (!d.has("amplitude") && !d.has("scale"))
      d.fail("amplitude", "missing (or scale: every part's own sway scaled)");
    w.wind.amplitude = d.number("amplitude", 0.0, 10.0, 0.0);
    w.wind.scale = d.number("scale", 0.0, 100.0, 0.0);
    w.wind.frequency_scale = d.number("frequency_scale", 0.01, 100.0, w.wind.frequency_scale);
    w.wind.frequency = d.number("frequency", 0.0, 20.0, w.wind.frequency);
    w.wind.gust = d.number("gust", 0.0, 10.0, 0.0);
    w.wind.gust_period = d.number("gust_period", 0.1, 3600.0, w.wind.gust_period);
  }
  w.flagged = r.number("flagged", 0.0, 1.0, w.flagged);
  w.false_flags = r.number("false_flags", 0.0, 1.0, w.false_flags);
  w.dual_return = r.flag("dual_return", false);
  return w;
}

Scene parseScene(const std::string& text, const std::string& source)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw SceneError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap())
    throw SceneError(source + ": the scene must be a YAML map with keys 'name', 'sensor' and 'objects'");
  const Reader r(source, root, "");
  r.allowOnly({"name", "description", "sensor", "objects", "camera", "reference", "weather"});
  Scene scene;
  scene.source = source;
  scene.name = r.text("name");
  const Reader s = r.child("sensor");
  s.allowOnly({"model", "position", "rpy_deg"});
  const std::string avia = "avia";
  scene.sensor = s.text("model", &avia);
  static const std::set<std::string> models = {"avia", "horizon", "mid40", "mid70", "mid360", "hap"};
  if (!models.count(scene.sensor))
    s.failAt("model", "unknown sensor '" + scene.sensor + "' (known: avia, horizon, mid40, mid70, mid360, hap)");
  scene.sensor_position = s.vector("position", 3, -kBig, kBig, nullptr);
  const Eigen::Vector3d rpy = rpyDeg(s);
  scene.sensor_roll = rpy.x();
  scene.sensor_pitch = rpy.y();
  scene.sensor_yaw = rpy.z();

  const YAML::Node objects = r.need("objects");
  if (!objects.IsSequence() || objects.size() == 0)
    r.fail("objects", "must be a non-empty list", &objects);
  std::set<std::string> names;
  int instance = 0;
  for (size_t i = 0; i < objects.size(); ++i)
  {
    const Reader orr = r.child(objects[i], "objects[" + std::to_string(i) + "]");
    SceneObject o = readObject(orr);
    if (!names.insert(o.name).second)
      orr.failAt("name", "duplicate object name '" + o.name + "'");
    if (o.dynamic)
      o.instance = ++instance;
    scene.objects.push_back(std::move(o));
  }
  if (instance >= kWeatherInstance)
    throw SceneError(source + ": more than 65534 dynamic objects (65535 marks weather returns)");
  readCamera(r, &scene);
  readReference(r, &scene);
  if (r.has("weather"))
    scene.weather = readWeather(r.child("weather"));
  return scene;
}

Scene loadScene(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw SceneError(path + ": cannot read the scene file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad())
    throw SceneError(path + ": cannot read the scene file (I/O error)");
  return parseScene(ss.str(), path);
}

double pathDuration(const SceneObject& o)
{
  if (o.path.empty())
    return 0.0;
  const std::vector<Leg> legs = legsOf(o);
  return legs.empty() ? 0.0 : legs.back().t1 - o.start_time;
}

ObjectPose objectPose(const SceneObject& o, double t)
{
  ObjectPose pose;
  pose.yaw = o.yaw;
  if (o.path.empty())
  {
    pose.position = o.position;
    return pose;
  }
  // Paths have a handful of legs: a linear walk is cheaper than any index, and the simulator
  // asks only once per time slice, not once per point.
  const std::vector<Leg> legs = legsOf(o);
  const double period = legs.back().t1 - o.start_time;
  double local = t;
  if (o.loop && period > 0.0 && t > o.start_time)
    local = o.start_time + std::fmod(t - o.start_time, period);
  const Leg* current = nullptr;
  const Leg* last_move = nullptr;
  for (const Leg& leg : legs)
  {
    if (leg.moving)
      last_move = &leg;
    if (local < leg.t1)
    {
      current = &leg;
      break;
    }
  }
  // Before the start: at the first waypoint, facing the first leg; after the end: at the last.
  const Leg* first_move = nullptr;
  for (const Leg& leg : legs)
    if (leg.moving)
    {
      first_move = &leg;
      break;
    }
  if (local < o.start_time || !current)
  {
    const bool before = local < o.start_time;
    pose.position = before ? o.path.front().position : legs.back().to;
    const Leg* facing = before ? first_move : last_move;
    if (facing)
      pose.yaw += headingOf(*facing);
    return pose;
  }
  const double span = current->t1 - current->t0;
  const double f = span > 0.0 ? std::clamp((local - current->t0) / span, 0.0, 1.0) : 1.0;
  pose.position = current->from + f * (current->to - current->from);
  pose.moving = current->moving && span > 0.0;
  const Leg* facing = current->moving ? current : (last_move ? last_move : first_move);
  if (facing)
    pose.yaw += headingOf(*facing);
  return pose;
}

double partSignedDistance(const Part& part, const Eigen::Vector3d& p)
{
  switch (part.shape)
  {
    case Shape::kPlane:
    {
      const double dx = std::max(std::abs(p.x()) - 0.5 * part.size.x(), 0.0);
      const double dy = std::max(std::abs(p.y()) - 0.5 * part.size.y(), 0.0);
      return std::sqrt(dx * dx + dy * dy + p.z() * p.z());
    }
    case Shape::kBox:
    {
      const Eigen::Vector3d q = p.cwiseAbs() - 0.5 * part.size;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case Shape::kCylinder:
    {
      const double dr = std::hypot(p.x(), p.y()) - part.size.x();
      const double dz = std::abs(p.z()) - 0.5 * part.size.z();
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
    }
    case Shape::kSphere: return p.norm() - part.size.x();
    case Shape::kEllipsoid:
    {
      const Eigen::Vector3d q = p.cwiseQuotient(part.size);
      const double k0 = q.norm();
      const double k1 = p.cwiseQuotient(part.size.cwiseProduct(part.size)).norm();
      return k1 > 0.0 ? k0 * (k0 - 1.0) / k1 : -part.size.minCoeff();
    }
  }
  return INFINITY;
}

double distanceToObject(const SceneObject& object, const ObjectPose& pose, const Eigen::Vector3d& p_world)
{
  const Eigen::Vector3d p_obj = pose.transform(object).inverse() * p_world;
  double best = INFINITY;
  for (const Part& part : object.parts)
    best = std::min(best, std::abs(partSignedDistance(part, part.rotation.transpose() * (p_obj - part.offset))));
  return best;
}

}  // namespace livox_surveillance
