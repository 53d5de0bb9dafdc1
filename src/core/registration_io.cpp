// Files of the registration job: transforms, correspondence YAML, Livox camera configs, PCD clouds.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "livox_surveillance/param_file.h"
#include "livox_surveillance/pcd_io.h"
#include "livox_surveillance/registration.h"

namespace livox_surveillance
{
namespace
{
std::runtime_error fileError(const std::string& path, const std::string& what)
{
  return std::runtime_error(path + ": " + what);
}

// Numbers of a text, commas and tabs counting as blanks; a token that is not a number is an error.
std::vector<double> parseNumbers(const std::string& path, const std::string& text)
{
  std::string s = text;
  for (char& c : s)
    if (c == ',' || c == '\t' || c == '\r')
      c = ' ';
  std::istringstream in(s);
  std::vector<double> out;
  std::string tok;
  while (in >> tok)
  {
    double v = 0.0;
    if (!parseFinite(tok, &v))
      throw fileError(path, "'" + tok + "' is not a finite number");
    out.push_back(v);
  }
  return out;
}

Eigen::Isometry3d rigidFrom16(const std::string& path, const std::string& what, const std::vector<double>& v)
{
  if (v.size() != 16)
    throw fileError(path, what + " has " + std::to_string(v.size()) + " numbers, a 4 x 4 matrix has 16");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      m(r, c) = v[4 * r + c];
  if (m.row(3).transpose() != Eigen::Vector4d(0, 0, 0, 1))
    throw fileError(path, what + ": the last row must be 0 0 0 1");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  // Published calibrations carry 6 digits: accept 1e-3 of orthonormality error, then re-orthonormalise.
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
    throw fileError(path, what + ": the 3 x 3 block is not a rotation");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

std::vector<double> yamlNumbers(const std::string& path, const YAML::Node& node, const std::string& key)
{
  if (!node.IsSequence())
    throw fileError(path, "'" + key + "' must be a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < node.size(); ++i)
  {
    double v = 0.0;
    try
    {
      v = node[i].as<double>();
    }
    catch (const YAML::Exception&)
    {
      throw fileError(path, "'" + key + "' entry " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(v))
      throw fileError(path, "'" + key + "' entry " + std::to_string(i) + " is not finite");
    out.push_back(v);
  }
  return out;
}
}  // namespace

void splitAlternatePoints(const Cloud& all, const Eigen::Isometry3d& target_from_source, Cloud* source,
                          Cloud* target)
{
  const Eigen::Isometry3d inv = target_from_source.inverse();
  source->clear();
  target->clear();
  for (size_t i = 0; i < all.size(); ++i)
  {
    const auto& p = all[i];
    if (i % 2 == 0)
      target->push_back(p);
    else
    {
      const Eigen::Vector3d q = inv * p.getVector3fMap().cast<double>();
      source->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
  }
}

void poseError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double* rot_deg, double* trans_m)
{
  const Eigen::Isometry3d d = a * b.inverse();
  *rot_deg = Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / M_PI;
  *trans_m = d.translation().norm();
}

std::string formatMatrix(const Eigen::Isometry3d& t)
{
  std::ostringstream out;
  out << std::setprecision(9);
  const Eigen::Matrix4d m = t.matrix();
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
      out << (c ? " " : "") << (std::abs(m(r, c)) < 1e-15 ? 0.0 : m(r, c));
    out << "\n";
  }
  return out.str();
}

Eigen::Isometry3d loadTransform(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw fileError(path, "cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return rigidFrom16(path, "the transform", parseNumbers(path, ss.str()));
}

void saveTransform(const std::string& path, const Eigen::Isometry3d& t)
{
  std::ofstream out(path);
  out << formatMatrix(t);
  out.close();
  if (!out)
    throw fileError(path, "cannot write");
}

CorrespondenceFile loadCorrespondences(const std::string& path)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::BadFile&)
  {
    throw fileError(path, "cannot open");
  }
  catch (const YAML::Exception& e)
  {
    throw fileError(path, std::string("not YAML: ") + e.what());
  }
  if (!root.IsMap())
    throw fileError(path, "expected a map with camera_matrix, distortion and correspondences");
  CorrespondenceFile f;
  for (const char* key : {"camera_matrix", "correspondences"})
    if (!root[key])
      throw fileError(path, std::string("missing '") + key + "'");
  const std::vector<double> k = yamlNumbers(path, root["camera_matrix"], "camera_matrix");
  if (k.size() != 9)
    throw fileError(path, "'camera_matrix' has " + std::to_string(k.size()) + " numbers, needs 9 (row-major)");
  for (int i = 0; i < 9; ++i)
    f.camera.K(i / 3, i % 3) = k[i];
  if (root["distortion"])
  {
    f.camera.distortion = yamlNumbers(path, root["distortion"], "distortion");
    const size_t n = f.camera.distortion.size();
    if (n != 0 && n != 4 && n != 5 && n != 8)
      throw fileError(path, "'distortion' has " + std::to_string(n) + " numbers, needs 4, 5 or 8 (OpenCV order)");
  }
  const YAML::Node c = root["correspondences"];
  if (!c.IsSequence())
    throw fileError(path, "'correspondences' must be a list of [u, v, x, y, z]");
  for (size_t i = 0; i < c.size(); ++i)
  {
    const std::string key = "correspondences[" + std::to_string(i) + "]";
    const std::vector<double> v = yamlNumbers(path, c[i], key);
    if (v.size() != 5)
      throw fileError(path, "'" + key + "' has " + std::to_string(v.size()) + " numbers, needs [u, v, x, y, z]");
    Correspondence2D3D cc;
    cc.pixel = Eigen::Vector2d(v[0], v[1]);
    cc.point = Eigen::Vector3d(v[2], v[3], v[4]);
    f.correspondences.push_back(cc);
  }
  return f;
}

LivoxCameraConfig loadLivoxCameraConfig(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw fileError(path, "cannot open");
  // Blocks are runs of numeric lines; label lines (Chinese text) and blank lines separate them.
  std::vector<std::vector<double>> blocks;
  std::vector<double> current;
  std::string line;
  auto flush = [&]() {
    if (!current.empty())
      blocks.push_back(current);
    current.clear();
  };
  while (std::getline(in, line))
  {
    bool numeric = false, blank = true;
    for (char ch : line)
    {
      if (!std::isspace(static_cast<unsigned char>(ch)))
        blank = false;
      if (std::isdigit(static_cast<unsigned char>(ch)))
        numeric = true;
    }
    const bool label = !blank && (static_cast<unsigned char>(line[line.find_first_not_of(" \t")]) >= 0x80 ||
                                  std::isalpha(static_cast<unsigned char>(line[line.find_first_not_of(" \t")])));
    if (blank || label || !numeric)
    {
      flush();
      continue;
    }
    const std::vector<double> v = parseNumbers(path, line);
    current.insert(current.end(), v.begin(), v.end());
  }
  flush();
  if (blocks.size() < 3)
    throw fileError(path, "expected blocks intrinsic (9), distortion (4/5), extrinsic (16)[, lidar extrinsic (16)], found " +
                              std::to_string(blocks.size()));
  LivoxCameraConfig cfg;
  if (blocks[0].size() != 9)
    throw fileError(path, "the intrinsic block has " + std::to_string(blocks[0].size()) + " numbers, needs 9");
  for (int i = 0; i < 9; ++i)
    cfg.camera.K(i / 3, i % 3) = blocks[0][i];
  const size_t nd = blocks[1].size();
  if (nd != 4 && nd != 5 && nd != 8)
    throw fileError(path, "the distortion block has " + std::to_string(nd) + " numbers, needs 4, 5 or 8");
  cfg.camera.distortion = blocks[1];
  cfg.camera_from_lidar = rigidFrom16(path, "the camera-lidar extrinsic", blocks[2]);
  if (blocks.size() > 3)
    cfg.vehicle_from_lidar = rigidFrom16(path, "the lidar extrinsic", blocks[3]);
  const std::string bad = validateCamera(cfg.camera);
  if (!bad.empty())
    throw fileError(path, bad);
  return cfg;
}

Cloud::Ptr loadPcdCloud(const std::string& path)
{
  const PointBuffer buf = loadPcd(path);
  const int fx = buf.layout.find("x"), fy = buf.layout.find("y"), fz = buf.layout.find("z");
  if (fx < 0 || fy < 0 || fz < 0)
    throw fileError(path, "the PCD has no x, y, z fields");
  Cloud::Ptr cloud(new Cloud);
  cloud->reserve(buf.size());
  for (size_t i = 0; i < buf.size(); ++i)
  {
    const uint8_t* p = buf.point(i);
    // The cloud holds floats: the return test is the one of what is stored.
    const float x = static_cast<float>(readAsDouble(p, buf.layout.fields[fx])),
                y = static_cast<float>(readAsDouble(p, buf.layout.fields[fy])),
                z = static_cast<float>(readAsDouble(p, buf.layout.fields[fz]));
    if (isReturn(x, y, z))
      cloud->push_back(pcl::PointXYZ(x, y, z));
  }
  return cloud;
}

}  // namespace livox_surveillance
