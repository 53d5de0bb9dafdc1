// Coarse registration: camera <- lidar by EPnP in RANSAC (OpenCV), refined by Ceres.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "livox_surveillance/registration.h"
#include "livox_surveillance/statistics.h"

namespace livox_surveillance
{
namespace
{
// Pixel residual of one correspondence for a pose stored as qx qy qz qw tx ty tz (Eigen order).
struct ReprojectionCost
{
  ReprojectionCost(const PinholeParams& cam, const Correspondence2D3D& c) : cam_(cam), c_(c) {}

  template <typename T>
  bool operator()(const T* pose, T* residual) const
  {
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose + 4);
    const Eigen::Matrix<T, 3, 1> p = q * c_.point.cast<T>() + t;
    T uv[2];
    if (!projectPinhole(cam_.k.data(), cam_.d.data(), p.data(), uv))
      return false;  // behind the camera: Ceres rejects the step
    residual[0] = uv[0] - T(c_.pixel.x());
    residual[1] = uv[1] - T(c_.pixel.y());
    return true;
  }

  const PinholeParams& cam_;
  Correspondence2D3D c_;
};

using Se3Manifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;

// Smallest / largest singular value of the centred points (0 when they lie on a line or a point).
template <int D>
double spreadRatio(const std::vector<Eigen::Matrix<double, D, 1>>& pts)
{
  Eigen::Matrix<double, D, 1> mean = Eigen::Matrix<double, D, 1>::Zero();
  for (const auto& p : pts)
    mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix<double, D, D> cov = Eigen::Matrix<double, D, D>::Zero();
  for (const auto& p : pts)
    cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, D, D>> es(cov);
  const auto ev = es.eigenvalues();  // ascending
  if (!(ev(D - 1) > 1e-18))
    return 0.0;
  return std::sqrt(std::max(0.0, ev(D - 2)) / ev(D - 1));  // second largest: a line has only one direction
}
}  // namespace

std::string validateCamera(const CameraIntrinsics& cam)
{
  const Eigen::Matrix3d& K = cam.K;
  if (!K.allFinite())
    return "the camera matrix is not finite";
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
    return "the camera matrix is not one: expected [fx s cx; 0 fy cy; 0 0 1]";
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0))
    return "the camera matrix is not one: fx and fy must be positive";
  if (K(0, 1) != 0.0)
    return "the camera matrix has a skew; OpenCV's model (and this package) supports none";
  const size_t n = cam.distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8)
    return "distortion has " + std::to_string(n) + " coefficients, needs 0, 4, 5 or 8 (OpenCV order)";
  for (double d : cam.distortion)
    if (!std::isfinite(d))
      return "a distortion coefficient is not finite";
  return "";
}

PinholeParams::PinholeParams(const CameraIntrinsics& cam)
{
  k = {cam.K(0, 0), cam.K(1, 1), cam.K(0, 2), cam.K(1, 2)};
  for (size_t i = 0; i < cam.distortion.size() && i < 8; ++i)
    d[i] = cam.distortion[i];
}

bool PinholeParams::project(const Eigen::Vector3d& p_cam, Eigen::Vector2d* uv) const
{
  return projectPinhole(k.data(), d.data(), p_cam.data(), uv->data());
}

PnpResult solvePnp(const std::vector<Correspondence2D3D>& corr, const CameraIntrinsics& cam, const PnpOptions& opt)
{
  PnpResult r;
  auto fail = [&r](const std::string& m) {
    r.ok = false;
    r.message = m;
    return r;
  };
  const std::string bad_cam = validateCamera(cam);
  if (!bad_cam.empty())
    return fail(bad_cam);
  if (corr.size() < 4)
    return fail("need at least 4 correspondences, got " + std::to_string(corr.size()));
  std::vector<Eigen::Vector3d> pts3;
  std::vector<Eigen::Vector2d> pts2;
  for (size_t i = 0; i < corr.size(); ++i)
  {
    if (!corr[i].pixel.allFinite() || !corr[i].point.allFinite())
      return fail("correspondence " + std::to_string(i) + " is not finite");
    pts3.push_back(corr[i].point);
    pts2.push_back(corr[i].pixel);
  }
  if (spreadRatio<3>(pts3) < 1e-3)
    return fail("the lidar points are collinear (or one point): the pose is not determined");
  if (spreadRatio<2>(pts2) < 1e-3)
    return fail("the pixels are collinear (or one pixel): the pose is not determined");

  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const auto& c : corr)
  {
    obj.emplace_back(c.point.x(), c.point.y(), c.point.z());
    img.emplace_back(c.pixel.x(), c.pixel.y());
  }
  cv::Mat K;
  cv::eigen2cv(cam.K, K);
  cv::Mat dist(static_cast<int>(cam.distortion.size()), 1, CV_64F);
  for (size_t i = 0; i < cam.distortion.size(); ++i)
    dist.at<double>(static_cast<int>(i)) = cam.distortion[i];
  cv::Mat rvec, tvec;
  std::vector<int> ransac_inliers;
  bool found = false;
  try
  {
    found = cv::solvePnPRansac(obj, img, K, dist, rvec, tvec, false, opt.ransac_iterations,
                               static_cast<float>(opt.ransac_threshold_px), opt.ransac_confidence, ransac_inliers,
                               cv::SOLVEPNP_EPNP);
  }
  catch (const cv::Exception& e)
  {
    return fail(std::string("cv::solvePnPRansac failed: ") + e.what());
  }
  const size_t min_inliers = static_cast<size_t>(std::max(4, opt.min_inliers));
  if (!found || ransac_inliers.size() < min_inliers || rvec.empty() || !cv::checkRange(rvec) || !cv::checkRange(tvec))
  {
    // Diagnose the commonest cause: points behind the camera reproject like their mirror image
    // through the camera centre, which a rigid pose cannot produce; the mirrored set then fits.
    std::vector<cv::Point3d> mirrored;
    for (const auto& p : obj)
      mirrored.emplace_back(-p.x, -p.y, -p.z);
    std::vector<int> mirror_inliers;
    cv::Mat rv, tv;
    try
    {
      if (cv::solvePnPRansac(mirrored, img, K, dist, rv, tv, false, opt.ransac_iterations,
                             static_cast<float>(opt.ransac_threshold_px), opt.ransac_confidence, mirror_inliers,
                             cv::SOLVEPNP_EPNP) &&
          mirror_inliers.size() >= std::max(min_inliers, ransac_inliers.size() + 1))
        return fail("the points lie behind the camera: the correspondences fit only as a mirror image (" +
                    std::to_string(mirror_inliers.size()) + " of " + std::to_string(corr.size()) +
                    "): no valid pose");
    }
    catch (const cv::Exception&)
    {
    }
    std::ostringstream m;
    m << "EPnP/RANSAC found no pose with " << min_inliers << " inliers within " << opt.ransac_threshold_px
      << " px (" << ransac_inliers.size() << " of " << corr.size() << "): all outliers?";
    return fail(m.str());
  }
  cv::Mat Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Matrix3d R;
  cv::cv2eigen(Rcv, R);
  Eigen::Quaterniond q(R);
  q.normalize();
  std::array<double, 7> pose{q.x(), q.y(), q.z(), q.w(), tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)};

  const PinholeParams pin(cam);
  auto poseIso = [&pose]() {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(pose[3], pose[0], pose[1], pose[2]).normalized().toRotationMatrix();
    t.translation() = Eigen::Vector3d(pose[4], pose[5], pose[6]);
    return t;
  };
  // Residual norm of every correspondence under the current pose; +inf behind the camera.
  auto residuals = [&](std::vector<double>* out, size_t* behind) {
    const Eigen::Isometry3d t = poseIso();
    out->assign(corr.size(), std::numeric_limits<double>::infinity());
    *behind = 0;
    for (size_t i = 0; i < corr.size(); ++i)
    {
      Eigen::Vector2d uv;
      if (pin.project(t * corr[i].point, &uv))
        (*out)[i] = (uv - corr[i].pixel).norm();
      else
        ++*behind;
    }
  };

  std::vector<bool> mask(corr.size(), false);
  for (int i : ransac_inliers)
    mask[i] = true;
  {
    // EPnP does not enforce chirality: a mirrored point set reprojects just as well from behind.
    const Eigen::Isometry3d t = poseIso();
    size_t in_front = 0;
    for (size_t i = 0; i < corr.size(); ++i)
      if (mask[i] && (t * corr[i].point).z() > 0)
        ++in_front;
      else
        mask[i] = false;
    if (in_front < min_inliers)
      return fail("the points lie behind the camera (" + std::to_string(ransac_inliers.size() - in_front) + " of " +
                  std::to_string(ransac_inliers.size()) + " RANSAC inliers): no valid pose");
  }

  // The reprojection problem over the correspondences in mask, solved in place on pose; robust
  // (Huber) while inliers are being sorted out, plain for the final solve and its covariance.
  std::unique_ptr<ceres::Problem> problem;
  auto solveOverMask = [&](bool robust, int iterations) {
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(po);
    problem->AddParameterBlock(pose.data(), 7, new Se3Manifold());
    for (size_t i = 0; i < corr.size(); ++i)
      if (mask[i])
        problem->AddResidualBlock(
            new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 7>(new ReprojectionCost(pin, corr[i])),
            robust ? new ceres::HuberLoss(opt.huber_px) : nullptr, pose.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = iterations;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, problem.get(), &summary);
    return summary.IsSolutionUsable() ? std::string() : "the Ceres refinement failed: " + summary.message;
  };
  for (int round = 0; round < 3; ++round)
  {
    const std::string err = solveOverMask(true, 50);
    if (!err.empty())
      return fail(err);
    // Re-gate every correspondence against the distribution of the inliers' residuals.
    std::vector<double> res;
    size_t behind = 0;
    residuals(&res, &behind);
    std::vector<double> in_res;
    for (size_t i = 0; i < corr.size(); ++i)
      if (mask[i])
        in_res.push_back(res[i]);
    const double med = median(in_res);
    std::vector<double> dev;
    for (double v : in_res)
      dev.push_back(std::abs(v - med));
    double gate = opt.refine_threshold_px > 0 ? opt.refine_threshold_px
                                              : std::max(1.0, med + opt.mad_k * 1.4826 * median(dev));
    gate = std::min(gate, opt.ransac_threshold_px);
    std::vector<bool> next(corr.size());
    size_t n = 0;
    for (size_t i = 0; i < corr.size(); ++i)
      n += (next[i] = res[i] <= gate);
    if (n < min_inliers)
      return fail("only " + std::to_string(n) + " correspondences reproject within " + std::to_string(gate) +
                  " px after refinement: too few inliers");
    const bool same = next == mask;
    mask = next;
    if (same)
      break;
  }
  // Final problem on the final inlier set for the covariance and RMSE.
  {
    const std::string err = solveOverMask(false, 20);
    if (!err.empty())
      return fail(err);
  }
  std::vector<double> res;
  size_t behind = 0;
  residuals(&res, &behind);
  double ss = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < corr.size(); ++i)
    if (mask[i])
    {
      if (!std::isfinite(res[i]))
        return fail("an inlier fell behind the camera during refinement: no valid pose");
      ss += res[i] * res[i];
      ++n;
    }
  r.camera_from_lidar = poseIso();
  r.inliers = n;
  r.inlier_mask = mask;
  r.rmse_px = std::sqrt(ss / n);

  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks{{pose.data(), pose.data()}};
  if (cov.Compute(blocks, problem.get()))
  {
    Eigen::Matrix<double, 6, 6, Eigen::RowMajor> c;
    if (cov.GetCovarianceMatrixInTangentSpace({pose.data()}, c.data()))
    {
      // Ceres assumes unit-variance residuals; scale by the measured pixel variance.
      const double dof = std::max(1.0, 2.0 * n - 6.0);
      r.covariance = c * (ss / dof);
      r.covariance_ok = r.covariance.allFinite();
    }
  }
  r.ok = true;
  std::ostringstream m;
  m << n << " of " << corr.size() << " correspondences inliers, RMSE " << r.rmse_px << " px";
  r.message = m.str();
  return r;
}

size_t drawLidarOverlay(cv::Mat* image, const Cloud& cloud, const CameraIntrinsics& cam,
                        const Eigen::Isometry3d& camera_from_lidar, double max_range_m,
                        const std::vector<bool>& highlight)
{
  if (!image || image->empty() || image->type() != CV_8UC3 || !(max_range_m > 0))
    return 0;
  // OpenCV's JET map once, as a 256-entry lookup.
  cv::Mat ramp(1, 256, CV_8UC1), jet;
  for (int i = 0; i < 256; ++i)
    ramp.at<uint8_t>(i) = static_cast<uint8_t>(255 - i);  // near = red end of JET
  cv::applyColorMap(ramp, jet, cv::COLORMAP_JET);
  const PinholeParams pin(cam);
  size_t drawn = 0;
  for (size_t i = 0; i < cloud.size(); ++i)
  {
    const Eigen::Vector3d p = cloud[i].getVector3fMap().cast<double>();
    if (!p.allFinite())
      continue;
    Eigen::Vector2d uv;
    if (!pin.project(camera_from_lidar * p, &uv))
      continue;
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (u < 0 || v < 0 || u >= image->cols || v >= image->rows)
      continue;
    cv::Scalar colour;
    if (i < highlight.size() && highlight[i])
      colour = cv::Scalar(0, 0, 255);
    else
    {
      const int k = static_cast<int>(std::min(1.0, p.norm() / max_range_m) * 255.0);
      const cv::Vec3b c = jet.at<cv::Vec3b>(k);
      colour = cv::Scalar(c[0], c[1], c[2]);
    }
    cv::circle(*image, cv::Point(u, v), 1, colour, cv::FILLED);
    ++drawn;
  }
  return drawn;
}

}  // namespace livox_surveillance
