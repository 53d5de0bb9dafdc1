// Fine registration: source -> target clouds by PCL ICP, or the default voxel pyramid with a Ceres
// point-to-plane finish and a median + MAD outlier gate.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <pcl/common/io.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/icp.h>

#include "livox_surveillance/registration.h"
#include "livox_surveillance/statistics.h"

namespace livox_surveillance
{
namespace
{
using Clock = std::chrono::steady_clock;
using NormalCloud = pcl::PointCloud<pcl::PointNormal>;
using Se3Manifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;

// Two threads at most: the machine's cores are shared and the benchmark compares like with like.
constexpr unsigned kNormalThreads = 2;

Cloud::Ptr finiteOnly(const Cloud& in)
{
  Cloud::Ptr out(new Cloud);
  out->reserve(in.size());
  for (const auto& p : in)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      out->push_back(p);
  return out;
}

Cloud::Ptr voxelDown(const Cloud::Ptr& in, double leaf)
{
  if (!(leaf > 0))
    return in;
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  grid.setLeafSize(static_cast<float>(leaf), static_cast<float>(leaf), static_cast<float>(leaf));
  grid.filter(*out);
  return out;
}

// Points with their normals (k nearest neighbours, FLANN); points whose normal is undefined dropped.
NormalCloud::Ptr withNormals(const Cloud::Ptr& in, int k)
{
  pcl::PointCloud<pcl::Normal> normals;
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(kNormalThreads);
  ne.setInputCloud(in);
  ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(k);
  ne.compute(normals);
  NormalCloud::Ptr out(new NormalCloud);
  out->reserve(in->size());
  for (size_t i = 0; i < in->size(); ++i)
  {
    const auto& n = normals[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z))
      continue;
    pcl::PointNormal p;
    p.x = (*in)[i].x;
    p.y = (*in)[i].y;
    p.z = (*in)[i].z;
    p.normal_x = n.normal_x;
    p.normal_y = n.normal_y;
    p.normal_z = n.normal_z;
    p.curvature = n.curvature;
    out->push_back(p);
  }
  return out;
}

// How well point-to-plane pairs on this reference fix all six degrees of freedom: smallest over
// largest eigenvalue of sum a a^T, a = [p x n; n], p centred and scaled to unit RMS radius.
// A plane leaves three directions free (ratio ~0), a corridor one. Hand-written: PCL has no such test.
double referenceCondition(const NormalCloud& ref)
{
  if (ref.empty())
    return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : ref)
    mean += Eigen::Vector3d(p.x, p.y, p.z);
  mean /= static_cast<double>(ref.size());
  double rms = 0.0;
  for (const auto& p : ref)
    rms += (Eigen::Vector3d(p.x, p.y, p.z) - mean).squaredNorm();
  rms = std::sqrt(rms / ref.size());
  if (!(rms > 0))
    return 0.0;
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& p : ref)
  {
    const Eigen::Vector3d q = (Eigen::Vector3d(p.x, p.y, p.z) - mean) / rms;
    const Eigen::Vector3d n(p.normal_x, p.normal_y, p.normal_z);
    Eigen::Matrix<double, 6, 1> a;
    a << q.cross(n), n;
    H += a * a.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(H);
  const auto ev = es.eigenvalues();
  return ev(5) > 0 ? std::max(0.0, ev(0)) / ev(5) : 0.0;
}

// Point-to-plane residual n . (T s - q) for a pose stored as qx qy qz qw tx ty tz.
struct PointToPlaneCost
{
  PointToPlaneCost(const Eigen::Vector3d& s, const Eigen::Vector3d& q, const Eigen::Vector3d& n) : s_(s), q_(q), n_(n)
  {
  }
  template <typename T>
  bool operator()(const T* pose, T* residual) const
  {
    const Eigen::Map<const Eigen::Quaternion<T>> rot(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    const Eigen::Matrix<T, 3, 1> p = rot * s_.cast<T>() + t;
    residual[0] = n_.cast<T>().dot(p - q_.cast<T>());
    return true;
  }
  Eigen::Vector3d s_, q_, n_;
};

Eigen::Isometry3d isoOf(const std::array<double, 7>& x)
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(x[3], x[0], x[1], x[2]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(x[4], x[5], x[6]);
  return t;
}

std::array<double, 7> arrayOf(const Eigen::Isometry3d& t)
{
  const Eigen::Quaterniond q(t.rotation());
  return {q.x(), q.y(), q.z(), q.w(), t.translation().x(), t.translation().y(), t.translation().z()};
}

// Share of source points with a target point within max_d, and the RMS point distance of those.
void fitnessOf(const Cloud& src, const pcl::KdTreeFLANN<pcl::PointXYZ>& tree, const Eigen::Isometry3d& T,
               double max_d, double* fitness, double* rmse)
{
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  size_t n = 0;
  double ss = 0.0;
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (const auto& p : src)
  {
    pcl::PointXYZ q;
    q.getVector3fMap() = Tf * p.getVector3fMap();
    if (tree.nearestKSearch(q, 1, idx, d2) == 1 && d2[0] <= max_d * max_d)
    {
      ++n;
      ss += d2[0];
    }
  }
  *fitness = src.empty() ? 0.0 : static_cast<double>(n) / src.size();
  *rmse = n ? std::sqrt(ss / n) : 0.0;
}

// A PCL ICP subclass only to read the iteration count, which PCL keeps protected.
template <class Base>
struct CountingIcp : Base
{
  int iterations() const { return this->nr_iterations_; }
};

struct Prepared
{
  Cloud::Ptr source, target;
};

}  // namespace

// One pyramid level of the reference: thinned points with normals, their xyz and k-d tree.
struct PreparedLevel
{
  double voxel = 0.0;
  NormalCloud::Ptr normals;
  Cloud::Ptr xyz;
  std::shared_ptr<pcl::KdTreeFLANN<pcl::PointXYZ>> tree;
};

struct PreparedTarget
{
  Cloud::Ptr cloud;                                        // finite points
  std::shared_ptr<pcl::KdTreeFLANN<pcl::PointXYZ>> tree;  // on cloud, for the fitness
  std::vector<PreparedLevel> levels;                       // pyramid_voxels_m in order ({0} when empty)
  std::vector<double> voxels;
  int normal_neighbours = 0;
  std::string error;  // why it cannot be registered against (empty: it can)
};

namespace
{

CloudRegistrationResult registerPcl(const Prepared& in, const Eigen::Isometry3d& init,
                                    const CloudRegistrationOptions& opt)
{
  CloudRegistrationResult r;
  const auto t0 = Clock::now();
  Eigen::Matrix4f final_t;
  bool converged = false;
  int iterations = 0;
  auto configure = [&opt](auto& icp) {
    icp.setMaxCorrespondenceDistance(opt.max_correspondence_m);
    icp.setMaximumIterations(opt.max_iterations);
    icp.setTransformationEpsilon(opt.tolerance_m * opt.tolerance_m);  // PCL compares the squared translation
    icp.setTransformationRotationEpsilon(std::cos(opt.tolerance_rad));
    icp.setEuclideanFitnessEpsilon(1e-12);
  };
  if (opt.method == RegistrationMethod::PclPointToPoint)
  {
    CountingIcp<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
    configure(icp);
    icp.setInputSource(in.source);
    icp.setInputTarget(in.target);
    Cloud aligned;
    icp.align(aligned, init.matrix().cast<float>());
    converged = icp.hasConverged();
    final_t = icp.getFinalTransformation();
    iterations = icp.iterations();
  }
  else
  {
    CountingIcp<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal>> icp;
    configure(icp);
    icp.setInputSource(withNormals(in.source, opt.normal_neighbours));
    icp.setInputTarget(withNormals(in.target, opt.normal_neighbours));
    NormalCloud aligned;
    icp.align(aligned, init.matrix().cast<float>());
    converged = icp.hasConverged();
    final_t = icp.getFinalTransformation();
    iterations = icp.iterations();
  }
  r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.iterations = iterations;
  r.converged = converged;
  Eigen::Matrix4d m = final_t.cast<double>();
  r.target_from_source.linear() = Eigen::Quaterniond(Eigen::Matrix3d(m.topLeftCorner<3, 3>())).normalized().toRotationMatrix();
  r.target_from_source.translation() = m.topRightCorner<3, 1>();
  return r;
}


CloudRegistrationResult registerPyramid(const Cloud::Ptr& source, const PreparedTarget& target,
                                        const Eigen::Isometry3d& init, const CloudRegistrationOptions& opt)
{
  CloudRegistrationResult r;
  const auto t0 = Clock::now();
  const std::vector<double>& voxels = target.voxels;
  const double finest = voxels.back();
  std::array<double, 7> x = arrayOf(init);
  // One loss for all residuals, declared before the problems that point to it (so it outlives them).
  const std::unique_ptr<ceres::LossFunction> huber = std::make_unique<ceres::HuberLoss>(opt.huber_m);
  std::unique_ptr<ceres::Problem> last_problem;
  std::vector<double> last_residuals;
  Cloud::Ptr src_level;
  bool converged = false;
  for (size_t level = 0; level < voxels.size(); ++level)
  {
    const double v = voxels[level];
    src_level = voxelDown(source, v);
    const NormalCloud::Ptr& tgt = target.levels[level].normals;
    if (tgt->size() < 6 || src_level->size() < 6)
    {
      r.message = "too few points at the " + std::to_string(v) + " m pyramid level";
      return r;
    }
    const pcl::KdTreeFLANN<pcl::PointXYZ>& tree = *target.levels[level].tree;
    // Coarser levels associate over proportionally larger distances (their points are sparser).
    const double gate_d = finest > 0 && v > finest ? opt.max_correspondence_m * v / finest : opt.max_correspondence_m;
    converged = false;
    std::vector<int> idx(1);
    std::vector<float> d2(1);
    for (int it = 0; it < opt.max_iterations; ++it)
    {
      ++r.iterations;
      const Eigen::Isometry3d T = isoOf(x);
      const Eigen::Isometry3f Tf = T.cast<float>();
      struct Pair
      {
        int s, t;
        double r;
      };
      std::vector<Pair> pairs;
      pairs.reserve(src_level->size());
      for (size_t i = 0; i < src_level->size(); ++i)
      {
        pcl::PointXYZ q;
        q.getVector3fMap() = Tf * (*src_level)[i].getVector3fMap();
        if (tree.nearestKSearch(q, 1, idx, d2) != 1 || d2[0] > gate_d * gate_d)
          continue;
        const auto& tp = (*tgt)[idx[0]];
        const double res = tp.getNormalVector3fMap().cast<double>().dot(
            (q.getVector3fMap() - tp.getVector3fMap()).cast<double>());
        pairs.push_back({static_cast<int>(i), idx[0], res});
      }
      if (pairs.size() < 6)
      {
        r.message = "only " + std::to_string(pairs.size()) + " point pairs within " + std::to_string(gate_d) +
                    " m: the clouds do not overlap";
        return r;
      }
      // Relative gate (in the spirit of the relative motion threshold): a pair is an outlier when its
      // residual is far out in the distribution of all pairs' residuals, not beyond a fixed distance.
      std::vector<double> absr(pairs.size());
      for (size_t i = 0; i < pairs.size(); ++i)
        absr[i] = std::abs(pairs[i].r);
      const double med = median(absr);
      std::vector<double> dev(absr.size());
      for (size_t i = 0; i < absr.size(); ++i)
        dev[i] = std::abs(absr[i] - med);
      const double gate_r = med + opt.mad_k * 1.4826 * median(dev);

      ceres::Problem::Options po;
      po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      auto problem = std::make_unique<ceres::Problem>(po);
      problem->AddParameterBlock(x.data(), 7, new Se3Manifold());
      std::vector<double> kept;
      for (size_t i = 0; i < pairs.size(); ++i)
      {
        if (absr[i] > gate_r)
          continue;
        const auto& sp = (*src_level)[pairs[i].s];
        const auto& tp = (*tgt)[pairs[i].t];
        problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PointToPlaneCost, 1, 7>(new PointToPlaneCost(
                                      sp.getVector3fMap().cast<double>(), tp.getVector3fMap().cast<double>(),
                                      tp.getNormalVector3fMap().cast<double>())),
                                  huber.get(), x.data());
        kept.push_back(pairs[i].r);
      }
      if (kept.size() < 6)
      {
        r.message = "too few inlier pairs after the residual gate";
        return r;
      }
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
      so.max_num_iterations = 10;
      so.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(so, problem.get(), &summary);
      if (!summary.IsSolutionUsable())
      {
        r.message = "the Ceres point-to-plane step failed: " + summary.message;
        return r;
      }
      double drot = 0, dtrans = 0;
      poseError(isoOf(x), T, &drot, &dtrans);
      last_problem = std::move(problem);
      last_residuals = kept;
      if (drot * M_PI / 180.0 < opt.tolerance_rad && dtrans < opt.tolerance_m)
      {
        converged = true;
        break;
      }
    }
  }
  r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.converged = converged;
  r.target_from_source = isoOf(x);
  // Inlier RMSE: point-to-plane residuals of the last association, after the last step.
  double ss = 0.0;
  for (double v : last_residuals)
    ss += v * v;
  r.inlier_rmse = last_residuals.empty() ? 0.0 : std::sqrt(ss / last_residuals.size());
  if (last_problem)
  {
    ceres::Covariance::Options co;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks{{x.data(), x.data()}};
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
    if (cov.Compute(blocks, last_problem.get()) && cov.GetCovarianceMatrixInTangentSpace({x.data()}, c.data()))
    {
      // Unit-variance residuals assumed by Ceres; scaled by the measured variance. Neighbouring pairs are
      // not independent, so this is a lower bound of the real uncertainty.
      r.covariance = c * (ss / std::max<double>(1.0, last_residuals.size() - 6.0));
      r.covariance_ok = r.covariance.allFinite();
    }
  }
  return r;
}
}  // namespace

std::string methodName(RegistrationMethod m)
{
  switch (m)
  {
    case RegistrationMethod::PclPointToPoint:
      return "point_to_point";
    case RegistrationMethod::PclPointToPlane:
      return "point_to_plane";
    case RegistrationMethod::PyramidCeres:
      return "pyramid_ceres";
  }
  return "unknown";
}

std::vector<std::string> methodNames() { return {"pyramid_ceres", "point_to_plane", "point_to_point"}; }

RegistrationMethod methodFromName(const std::string& name)
{
  for (auto m : {RegistrationMethod::PyramidCeres, RegistrationMethod::PclPointToPlane,
                 RegistrationMethod::PclPointToPoint})
    if (methodName(m) == name)
      return m;
  throw std::invalid_argument("unknown registration method '" + name +
                              "' (known: pyramid_ceres, point_to_plane, point_to_point)");
}

std::shared_ptr<const PreparedTarget> prepareTarget(const Cloud& target, const CloudRegistrationOptions& opt)
{
  auto p = std::make_shared<PreparedTarget>();
  p->cloud = finiteOnly(target);
  p->voxels = opt.pyramid_voxels_m.empty() ? std::vector<double>{0.0} : opt.pyramid_voxels_m;
  p->normal_neighbours = opt.normal_neighbours;
  if (p->cloud->size() < opt.min_points)
  {
    p->error = "the reference has " + std::to_string(p->cloud->size()) + " finite points, needs " +
               std::to_string(opt.min_points);
    return p;
  }
  p->tree = std::make_shared<pcl::KdTreeFLANN<pcl::PointXYZ>>();
  p->tree->setInputCloud(p->cloud);
  for (double v : p->voxels)
  {
    PreparedLevel l;
    l.voxel = v;
    l.normals = withNormals(voxelDown(p->cloud, v), opt.normal_neighbours);
    l.xyz.reset(new Cloud);
    pcl::copyPointCloud(*l.normals, *l.xyz);
    l.tree = std::make_shared<pcl::KdTreeFLANN<pcl::PointXYZ>>();
    if (!l.xyz->empty())
      l.tree->setInputCloud(l.xyz);
    p->levels.push_back(l);
  }
  // The 6-DOF check on the coarsest level (the first), so it costs little.
  const double cond = referenceCondition(*p->levels.front().normals);
  if (cond < opt.min_condition)
  {
    std::ostringstream m;
    m << "the reference constrains fewer than 6 degrees of freedom (condition " << cond << " < " << opt.min_condition
      << "): a single plane or a corridor cannot fix the pose";
    p->error = m.str();
  }
  return p;
}

size_t preparedSize(const PreparedTarget& target) { return target.cloud ? target.cloud->size() : 0; }

CloudRegistrationResult registerClouds(const Cloud& source, const Cloud& target, const Eigen::Isometry3d& init,
                                       const CloudRegistrationOptions& opt)
{
  return registerClouds(source, *prepareTarget(target, opt), init, opt);
}

CloudRegistrationResult registerClouds(const Cloud& source, const PreparedTarget& target, const Eigen::Isometry3d& init,
                                       const CloudRegistrationOptions& opt)
{
  CloudRegistrationResult bad;
  bad.target_from_source = init;  // a refused registration hands back the transform it was given
  auto fail = [&bad](const std::string& m) {
    bad.ok = false;
    bad.message = m;
    return bad;
  };
  if (!init.matrix().allFinite())
    return fail("the initial transform is not finite");
  if (!(opt.max_correspondence_m > 0) || opt.max_iterations < 1)
    return fail("max_correspondence_m must be positive and max_iterations at least 1");
  const std::vector<double> voxels = opt.pyramid_voxels_m.empty() ? std::vector<double>{0.0} : opt.pyramid_voxels_m;
  if (voxels != target.voxels || opt.normal_neighbours != target.normal_neighbours)
    return registerClouds(source, *prepareTarget(*target.cloud, opt), init, opt);  // prepared for other options
  const Cloud::Ptr src = finiteOnly(source);
  if (src->size() < opt.min_points)
    return fail("the source has " + std::to_string(src->size()) + " finite points, needs " +
                std::to_string(opt.min_points));
  if (!target.error.empty())
    return fail(target.error);
  CloudRegistrationResult r;
  if (opt.method == RegistrationMethod::PyramidCeres)
    r = registerPyramid(src, target, init, opt);
  else
  {
    Prepared in;
    in.source = src;
    in.target = target.cloud;
    r = registerPcl(in, init, opt);
  }
  if (!r.message.empty())
    return fail(r.message);
  if (!r.target_from_source.matrix().allFinite())
    return fail("the registration produced a non-finite transform");
  // Fitness and (for the PCL methods) RMSE on the full-resolution source, same for every method.
  double rmse = 0.0;
  fitnessOf(*src, *target.tree, r.target_from_source, opt.max_correspondence_m, &r.fitness, &rmse);
  if (opt.method != RegistrationMethod::PyramidCeres)
    r.inlier_rmse = rmse;
  if (r.fitness < opt.min_fitness)
  {
    std::ostringstream m;
    m << "the clouds do not overlap: only " << 100.0 * r.fitness << " % of the source lies within "
      << opt.max_correspondence_m << " m of the reference after registration (needs " << 100.0 * opt.min_fitness
      << " %)";
    return fail(m.str());
  }
  if (!r.converged)
    return fail("the ICP did not converge in " + std::to_string(opt.max_iterations) + " iterations (" +
                methodName(opt.method) + ")");
  r.ok = true;
  std::ostringstream m;
  m << methodName(opt.method) << ": fitness " << r.fitness << ", RMSE " << r.inlier_rmse << " m, " << r.iterations
    << " iterations";
  r.message = m.str();
  return r;
}

}  // namespace livox_surveillance
