// Job 3: object polygons, the hole fills (border vote, binning mode, baselines), fill metrics, object memory.
#include "livox_surveillance/background_interpolation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>
#include <yaml-cpp/yaml.h>

#include "livox_surveillance/param_file.h"
#include "livox_surveillance/point_buffer.h"

namespace livox_surveillance
{
namespace
{
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The 8 walking directions of border_vote: (dx, dy), the first four looking up / left (computed in
// the top-down sweep), the last four their opposites (bottom-up sweep).
constexpr int kDx[8] = {0, -1, -1, 1, 0, 1, 1, -1};
constexpr int kDy[8] = {-1, 0, -1, -1, 1, 0, 1, 1};

// What a removed pixel sees walking in one direction to the hole's border.
struct Ray
{
  float q;         // inverse range of the border pixel; 0 for no return; -1 when the walk left the image
  float g;         // change of q per step inwards, read just outside the hole (0 when unknown)
  uint16_t steps;  // steps to the border pixel
};

// The border pixel's (bx, by) surface as seen from inside along direction K: q and its slope,
// read on the border pixel and the 3 kept pixels beyond it, when they belong to one surface. A
// template so that each direction's steps are constants.
template <int K>
Ray borderRay(const float* I, const uint8_t* m, int W, int H, int bx, int by, float tol, bool extrapolate)
{
  constexpr int dx = kDx[K], dy = kDy[K];
  Ray r{0.f, 0.f, 1};
  const float rb = I[by * W + bx];
  if (!isReturn(rb))
    return r;
  r.q = 1.f / rb;
  if (!extrapolate)
    return r;
  const int ox = bx + 3 * dx, oy = by + 3 * dy;
  if (ox < 0 || oy < 0 || ox >= W || oy >= H)
    return r;
  float qo = 0.f;
  for (int t = 1; t <= 3; ++t)
  {
    const int qp = (by + t * dy) * W + (bx + t * dx);
    const float rt = I[qp];
    if (m[qp] || !isReturn(rt))
      return r;
    qo = 1.f / rt;
    if (std::fabs(qo - r.q) > tol * r.q * t)
      return r;
  }
  r.g = (r.q - qo) / 3.f;
  return r;
}

// A run of removed pixels: [x0, x1) of row y.
struct Run
{
  int y, x0, x1;
};

// Runs of nonzero pixels of @p removed inside @p roi, rows top-down, runs left to right; kept
// pixels are skipped 8 at a time (most of the lattice is kept).
void removedRuns(const cv::Mat& removed, const cv::Rect& roi, std::vector<Run>* runs)
{
  runs->clear();
  const int xe = roi.x + roi.width;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
  {
    const uint8_t* m = removed.ptr<uint8_t>(y);
    int x = roi.x;
    while (x < xe)
    {
      for (uint64_t word; x + 8 <= xe; x += 8)
      {
        std::memcpy(&word, m + x, 8);
        if (word)
          break;
      }
      while (x < xe && !m[x])
        ++x;
      if (x >= xe)
        break;
      const int x0 = x;
      while (x < xe && m[x])
        ++x;
      runs->push_back(Run{y, x0, x});
    }
  }
}

// Four of a removed pixel's rays, lane l = direction k (top-down sweep) or k - 4 (bottom-up
// sweep), laid out for the vote's 4-lane vectors: q and g as in Ray, s = steps as a float.
struct alignas(16) Rays4
{
  float q[4], g[4], s[4];
};

inline void setRay(Rays4* R, int l, const Ray& r)
{
  R->q[l] = r.q, R->g[l] = r.g, R->s[l] = r.steps;
}
inline void outRay(Rays4* R, int l)
{
  R->q[l] = -1.f, R->g[l] = 0.f, R->s[l] = 0.f;
}
// The ray of the removed neighbour the direction steps to, one step longer (the steps of a ray
// that left the image are never read: the vote skips it; the vote caps the steps at 65,535).
inline void takeOver(Rays4* R, const Rays4& from, int l)
{
  R->q[l] = from.q[l], R->g[l] = from.g[l], R->s[l] = from.s[l] + 1.f;
}

struct Cand
{
  float q;  // inverse range
  float w;
};

// The vote of one removed pixel from its 8 rays (@p A: directions 0-3, @p B: 4-7), 4 directions
// per vector (OpenCV's universal intrinsics); the sums are added lane by lane in direction
// order, so the result is bit-identical to the scalar vote of the straightforward walk.
float voteRays(const Rays4& A, const Rays4& B, float q_max, float tol, float inv_diag)
{
  using namespace cv;
  const v_float32x4 zero = v_setzero_f32(), one = v_setall_f32(1.f), half = v_setall_f32(0.5f),
                    two = v_setall_f32(2.f), qmx = v_setall_f32(q_max), cap = v_setall_f32(65535.f);
  const v_float32x4 diag(1.f, 1.f, inv_diag, inv_diag);  // directions 2, 3 (6, 7) are diagonal
  v_float32x4 q[2], w[2], valid[2], none[2], cand[2];
  const Rays4* S[2] = {&A, &B};
  for (int h = 0; h < 2; ++h)
  {
    // Steps capped as a 16-bit count would be (exact in a float: a ray is shorter than 2^24).
    const v_float32x4 qb = v_load(S[h]->q), g = v_load(S[h]->g), s = v_min(v_load(S[h]->s), cap);
    w[h] = diag * (one / s);  // evidence: 1 / distance (a diagonal step is sqrt 2 long)
    // The border's surface continued inwards along its slope, never more than a factor 2 from
    // the border's own inverse range (with g = 0, qe is qb itself).
    const v_float32x4 qe = qb + g * s;
    q[h] = v_select((qe > qb * half) & (qe < qb * two), qe, qb);
    valid[h] = qb > zero;  // a return (q < 0: the walk left the image; q = 0: no return)
    none[h] = qb == zero;
    cand[h] = valid[h] & (q[h] <= qmx);  // not nearer than the removed object
  }
  const bool any_none = v_check_any(none[0] | none[1]);
  bool any_cand = v_check_any(cand[0] | cand[1]);
  if (!any_cand && !any_none)  // nothing behind the object around it: the nearer surfaces after all
  {
    cand[0] = valid[0], cand[1] = valid[1];
    any_cand = v_check_any(valid[0] | valid[1]);
  }
  if (!any_cand)
    return kNaN;
  float none_w = 0.f;  // evidence of no return
  if (any_none)
  {
    float wn[8];
    v_store(wn, w[0] & none[0]);
    v_store(wn + 4, w[1] & none[1]);
    for (int k = 0; k < 8; ++k)
      none_w += wn[k];
  }
  // Common case: every candidate on one surface (no sort, no grouping).
  const v_float32x4 inf = v_setall_f32(std::numeric_limits<float>::infinity());
  const float qmin = v_reduce_min(v_min(v_select(cand[0], q[0], inf), v_select(cand[1], q[1], inf)));
  const float qmax = v_reduce_max(v_max(v_select(cand[0], q[0], zero), v_select(cand[1], q[1], zero)));
  if (qmax - qmin <= tol * qmin)
  {
    // sw (lane 0) and swq (lane 1) summed together, direction by direction in order: the zips
    // put direction k's weight and weighted inverse range side by side.
    v_float32x4 acc = zero;
    for (int h = 0; h < 2; ++h)
    {
      v_float32x4 lo, hi;
      v_zip(w[h] & cand[h], (w[h] * q[h]) & cand[h], lo, hi);
      acc = acc + lo;
      acc = acc + v_rotate_right<2>(lo);
      acc = acc + hi;
      acc = acc + v_rotate_right<2>(hi);
    }
    const float sw = acc.get0(), swq = v_rotate_right<1>(acc).get0();
    return sw > none_w ? sw / swq : kNaN;
  }
  // Several surfaces: the candidates in direction order, sorted by inverse range, grouped.
  float qa[8], wa[8];
  v_store(qa, q[0]);
  v_store(qa + 4, q[1]);
  v_store(wa, w[0]);
  v_store(wa + 4, w[1]);
  const int bits = v_signmask(cand[0]) | v_signmask(cand[1]) << 4;
  Cand c[8];
  int nc = 0;
  for (int k = 0; k < 8; ++k)
    if (bits >> k & 1)
      c[nc++] = Cand{qa[k], wa[k]};
  for (int a = 1; a < nc; ++a)  // insertion sort of at most 8
    for (int b = a; b > 0 && c[b].q < c[b - 1].q; --b)
      std::swap(c[b], c[b - 1]);
  float best_w = none_w, best_q = 0.f;
  for (int a = 0; a < nc;)
  {
    int e = a + 1;
    float sw = c[a].w, swq = c[a].w * c[a].q;
    while (e < nc && c[e].q - c[e - 1].q <= tol * c[e].q)
    {
      sw += c[e].w;
      swq += c[e].w * c[e].q;
      ++e;
    }
    if (sw > best_w)
    {
      best_w = sw;
      best_q = swq / sw;
    }
    a = e;
  }
  return best_q > 0.f ? 1.f / best_q : kNaN;
}

// --- border_vote (ours, written by hand: no OpenCV routine does this) --------------------------
// Each removed pixel looks along 8 directions to the first kept pixel of the hole's border. Each
// such border pixel is a candidate surface: its inverse range, continued inwards along the slope
// the surface has just outside the hole (1/r is linear along a plane seen through a lattice line,
// to second order in the angle), so a floor or facade seen at an angle stays a plane instead of
// bending as averaged ranges do. Candidates nearer than the removed pixel's own value (minus
// object_tolerance) are dropped: whatever the background image showed there hides everything
// nearer. The candidates are grouped into surfaces (inverse ranges within a relative tolerance; no
// return is one more surface) and the surface with the most evidence wins, evidence being the sum
// of 1 / distance over its candidates; the pixel gets that surface's distance-weighted inverse
// range (linear interpolation between opposite borders), or no return when the no-return surface
// wins (ties too: never invent a return).
//
// The walks (by hand, the distance-transform way): two sweeps over the runs of removed pixels,
// top-down for the 4 directions looking up / left, then bottom-up for the 4 others; each
// direction takes over the ray of the removed neighbour it steps to, found through the previous
// row's pixel -> number buffer (one lattice row, not a lattice-sized table; top-down, whose rays
// are kept per pixel for the vote), in the row below's rays (bottom-up: two rows of rays) or as
// the run's previous pixel, so each ray costs one step whatever the hole's size, and each border
// pixel's surface is read once per direction. The vote is done in the second sweep as soon as a pixel's
// 8 rays are known; writing the fill into the image there is safe: the sweeps read the image at
// kept pixels only.
void fillBorderVote(cv::Mat* img, const cv::Mat& removed, const cv::Mat& object_range, const InterpolationConfig& c,
                    const std::vector<Run>& runs)
{
  const int W = removed.cols, H = removed.rows;
  const float tol = static_cast<float>(c.surface_tolerance);
  const bool ex = c.extrapolate;
  thread_local std::vector<Rays4> up_tl, down_tl;  // up: per removed pixel, raster order; down: two lattice rows
  thread_local std::vector<int32_t> row_a_tl, row_b_tl;
  // Plain references: every use of a thread_local in a shared library is a __tls_get_addr call.
  std::vector<Rays4>& up = up_tl;
  std::vector<Rays4>& down = down_tl;
  size_t n = 0;
  for (const Run& r : runs)
    n += static_cast<size_t>(r.x1 - r.x0);
  if (n == 0)
    return;
  up.resize(n);
  down.resize(2 * static_cast<size_t>(W));
  row_a_tl.resize(W);
  row_b_tl.resize(W);
  int32_t* prev = row_a_tl.data();  // pixel -> number in the previous sweep row
  int32_t* cur = row_b_tl.data();
  float* I = img->ptr<float>();
  const uint8_t* m = removed.ptr<uint8_t>();
  const float* O = object_range.empty() ? nullptr : object_range.ptr<float>();
  const float obj_tol = static_cast<float>(c.object_tolerance);
  const float inv_diag = 1.f / std::sqrt(2.f);
  Rays4* U = up.data();
  // Top-down: directions 0 (up), 1 (left), 2 (up-left), 3 (up-right).
  int32_t i = 0;
  for (size_t r = 0; r < runs.size();)
  {
    const int y = runs[r].y;
    std::swap(prev, cur);
    const uint8_t* mu = y > 0 ? m + static_cast<size_t>(y - 1) * W : nullptr;
    for (; r < runs.size() && runs[r].y == y; ++r)
    {
      const int x0 = runs[r].x0, x1 = runs[r].x1;
      for (int x = x0; x < x1; ++x, ++i)
      {
        Rays4* R = U + i;
        if (!mu)
        {
          outRay(R, 0), outRay(R, 2), outRay(R, 3);
        }
        else
        {
          if (mu[x])
            takeOver(R, U[prev[x]], 0);
          else
            setRay(R, 0, borderRay<0>(I, m, W, H, x, y - 1, tol, ex));
          if (x == 0)
            outRay(R, 2);
          else if (mu[x - 1])
            takeOver(R, U[prev[x - 1]], 2);
          else
            setRay(R, 2, borderRay<2>(I, m, W, H, x - 1, y - 1, tol, ex));
          if (x == W - 1)
            outRay(R, 3);
          else if (mu[x + 1])
            takeOver(R, U[prev[x + 1]], 3);
          else
            setRay(R, 3, borderRay<3>(I, m, W, H, x + 1, y - 1, tol, ex));
        }
        if (x > x0)
          takeOver(R, U[i - 1], 1);
        else if (x == 0)
          outRay(R, 1);
        else
          setRay(R, 1, borderRay<1>(I, m, W, H, x - 1, y, tol, ex));
        cur[x] = i;
      }
    }
  }
  // Bottom-up: directions 4 (down), 5 (right), 6 (down-right), 7 (down-left), lanes 0-3; then the vote.
  // The rays of the row below are only needed for this row's: two rows of them, not one per pixel.
  Rays4* dprev = down.data();  // the row below, indexed by x
  Rays4* dcur = dprev + W;
  float last_obj = kNaN, q_max = std::numeric_limits<float>::max();  // NaN: never equal, computed at the first pixel
  for (size_t r = runs.size(); r > 0;)
  {
    const int y = runs[r - 1].y;
    std::swap(dprev, dcur);
    const uint8_t* md = y < H - 1 ? m + static_cast<size_t>(y + 1) * W : nullptr;
    for (; r > 0 && runs[r - 1].y == y; --r)
    {
      const int x0 = runs[r - 1].x0, x1 = runs[r - 1].x1;
      for (int x = x1 - 1; x >= x0; --x)
      {
        --i;
        Rays4* R = dcur + x;
        if (!md)
        {
          outRay(R, 0), outRay(R, 2), outRay(R, 3);
        }
        else
        {
          if (md[x])
            takeOver(R, dprev[x], 0);
          else
            setRay(R, 0, borderRay<4>(I, m, W, H, x, y + 1, tol, ex));
          if (x == W - 1)
            outRay(R, 2);
          else if (md[x + 1])
            takeOver(R, dprev[x + 1], 2);
          else
            setRay(R, 2, borderRay<6>(I, m, W, H, x + 1, y + 1, tol, ex));
          if (x == 0)
            outRay(R, 3);
          else if (md[x - 1])
            takeOver(R, dprev[x - 1], 3);
          else
            setRay(R, 3, borderRay<7>(I, m, W, H, x - 1, y + 1, tol, ex));
        }
        if (x < x1 - 1)
          takeOver(R, dcur[x + 1], 1);
        else if (x == W - 1)
          outRay(R, 1);
        else
          setRay(R, 1, borderRay<5>(I, m, W, H, x + 1, y, tol, ex));
        const size_t p = static_cast<size_t>(y) * W + x;
        const float obj = O ? O[p] : kNaN;
        // The largest inverse range a candidate may have: 1 / (object's value - tolerance); the
        // division only when the object's value changes (it is one value over most of a hole).
        if (!(obj == last_obj))
        {
          last_obj = obj;
          q_max = (c.behind_object && std::isfinite(obj) && obj > obj_tol) ? 1.f / (obj - obj_tol)
                                                                           : std::numeric_limits<float>::max();
        }
        I[p] = voteRays(U[i], *R, q_max, tol, inv_diag);
      }
    }
  }
}

// --- binning_mode (the source paper, written by hand) -----------------------------------------
// Raster scan (rows top-down, columns left to right) over the removed pixels. Pixel 5 of the 3x3
// mask numbered 1-9 row-major is filled from neighbours 1, 2, 3, 4 and 7 that are known: kept
// pixels, or removed pixels already filled by this scan (filled as no return counts as no return);
// removed pixels not yet filled do not count. The finite depths go into a 10-bin histogram over
// [0, peak], peak = the image's largest finite range (the paper's 65,535 of a 16-bit image, bin
// width 65,535 / 10). rank_1 and rank_2 are the upper edges of the most and second most frequent
// non-empty bins (ties: the farther bin; one non-empty bin: rank_2 = rank_1). With lo/hi the
// smaller/larger of the two, each neighbour goes into one of four sets: no return; d <= lo;
// lo < d <= hi; hi < d <= the removed object's value at pixel 5 (unbounded when unknown); a
// neighbour beyond that is in no set. Pixel 5 is the mean of the most frequent set; the no-return
// set wins ties (pixel 5 stays no return), other ties go to the farther set. Pixels with no known
// neighbour are left for a further scan; those still empty when a scan fills nothing stay no return.
void fillBinningMode(cv::Mat* img, const cv::Mat& removed, const cv::Mat& object_range)
{
  const int W = img->cols, H = img->rows;
  float* I = img->ptr<float>();
  float peak = 0.f;
  for (int p = 0; p < W * H; ++p)
    if (!removed.ptr<uint8_t>()[p] && isReturn(I[p]))
      peak = std::max(peak, I[p]);
  const float bw = peak > 0.f ? peak / 10.f : 1.f;
  cv::Mat state;  // 0 known, 1 removed and not yet filled
  removed.convertTo(state, CV_8U);
  state.setTo(1, removed);
  const uint8_t* st = state.ptr<uint8_t>();
  uint8_t* stw = state.ptr<uint8_t>();
  std::vector<int> pending;
  for (int p = 0; p < W * H; ++p)
    if (st[p])
      pending.push_back(p);
  const int ndx[5] = {-1, 0, 1, -1, -1}, ndy[5] = {-1, -1, -1, 0, 1};
  while (!pending.empty())
  {
    std::vector<int> left;
    for (int p : pending)
    {
      const int x = p % W, y = p / W;
      float v[5];
      int nv = 0, none = 0;
      for (int k = 0; k < 5; ++k)
      {
        const int xx = x + ndx[k], yy = y + ndy[k];
        if (xx < 0 || yy < 0 || xx >= W || yy >= H || st[yy * W + xx])
          continue;
        const float r = I[yy * W + xx];
        if (isReturn(r))
          v[nv++] = r;
        else
          ++none;
      }
      if (nv == 0 && none == 0)
      {
        left.push_back(p);
        continue;
      }
      stw[p] = 0;
      if (nv == 0)
      {
        I[p] = kNaN;
        continue;
      }
      int hist[10] = {0};
      for (int k = 0; k < nv; ++k)
        ++hist[std::min(9, static_cast<int>(v[k] / bw))];
      int b1 = -1, b2 = -1;
      for (int b = 9; b >= 0; --b)  // from the far end: ties go to the farther bin
        if (hist[b] && (b1 < 0 || hist[b] > hist[b1]))
          b1 = b;
      for (int b = 9; b >= 0; --b)
        if (hist[b] && b != b1 && (b2 < 0 || hist[b] > hist[b2]))
          b2 = b;
      const float rank1 = (b1 + 1) * bw, rank2 = b2 >= 0 ? (b2 + 1) * bw : rank1;
      const float lo = std::min(rank1, rank2), hi = std::max(rank1, rank2);
      const float obj = object_range.empty() ? kNaN : object_range.ptr<float>()[p];
      int cnt[3] = {0, 0, 0};
      float sum[3] = {0.f, 0.f, 0.f};
      for (int k = 0; k < nv; ++k)
      {
        const int s = v[k] <= lo ? 0 : v[k] <= hi ? 1 : (!std::isfinite(obj) || v[k] <= obj) ? 2 : -1;
        if (s >= 0)
          ++cnt[s], sum[s] += v[k];
      }
      int best = 2;
      for (int s = 1; s >= 0; --s)
        if (cnt[s] > cnt[best])
          best = s;
      I[p] = (none >= cnt[best] || cnt[best] == 0) ? kNaN : sum[best] / cnt[best];
    }
    if (left.size() == pending.size())
    {
      for (int p : left)
        I[p] = kNaN;
      break;
    }
    pending.swap(left);
  }
}

// --- bounding box baseline (by hand): linear along the row and the column between the box border's
// kept pixels, the two averaged; a side without a return contributes the other side's value.
void fillBoundingBox(cv::Mat* img, const cv::Mat& removed)
{
  const int W = img->cols, H = img->rows;
  cv::Mat src = img->clone();
  auto lerp = [](float a, float b, float t) {
    const bool fa = isReturn(a), fb = isReturn(b);
    if (fa && fb)
      return a + (b - a) * t;
    return fa ? a : fb ? b : kNaN;
  };
  cv::Mat horiz(H, W, CV_32F, cv::Scalar(kNaN)), vert(H, W, CV_32F, cv::Scalar(kNaN));
  for (int y = 0; y < H; ++y)
  {
    const uint8_t* m = removed.ptr<uint8_t>(y);
    const float* s = src.ptr<float>(y);
    for (int x = 0; x < W;)
    {
      if (!m[x])
      {
        ++x;
        continue;
      }
      int e = x;
      while (e < W && m[e])
        ++e;
      const float a = x > 0 ? s[x - 1] : kNaN, b = e < W ? s[e] : kNaN;
      for (int t = x; t < e; ++t)
        horiz.at<float>(y, t) = lerp(a, b, static_cast<float>(t - x + 1) / (e - x + 1));
      x = e;
    }
  }
  for (int x = 0; x < W; ++x)
    for (int y = 0; y < H;)
    {
      if (!removed.at<uint8_t>(y, x))
      {
        ++y;
        continue;
      }
      int e = y;
      while (e < H && removed.at<uint8_t>(e, x))
        ++e;
      const float a = y > 0 ? src.at<float>(y - 1, x) : kNaN, b = e < H ? src.at<float>(e, x) : kNaN;
      for (int t = y; t < e; ++t)
        vert.at<float>(t, x) = lerp(a, b, static_cast<float>(t - y + 1) / (e - y + 1));
      y = e;
    }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (removed.at<uint8_t>(y, x))
      {
        const float h = horiz.at<float>(y, x), v = vert.at<float>(y, x);
        img->at<float>(y, x) = isReturn(h) && isReturn(v) ? 0.5f * (h + v) : isReturn(h) ? h : v;
      }
}

// --- cv::inpaint: no return has no value to diffuse, so the range (0 at no return) and a validity
// channel (full scale at a return, 0 at none) are inpainted alike; a filled pixel is range / validity
// where the inpainted validity is at least one half, else no return (normalised convolution, the
// inpaint's way). Both run on 16-bit images (range scaled so the image's largest range is 65,000):
// OpenCV 4.6's INPAINT_TELEA on CV_32F adds an offset (an all-zero image comes back 1.86, measured).
void fillInpaint(cv::Mat* img, const cv::Mat& removed, double radius, int flags)
{
  float peak = 0.f;
  for (size_t p = 0; p < img->total(); ++p)
    if (isReturn(img->ptr<float>()[p]) && !removed.ptr<uint8_t>()[p])
      peak = std::max(peak, img->ptr<float>()[p]);
  const float scale = peak > 0.f ? 65000.f / peak : 1.f;
  cv::Mat valid(img->size(), CV_16U), range(img->size(), CV_16U);
  for (size_t p = 0; p < img->total(); ++p)
  {
    const float r = img->ptr<float>()[p];
    const bool ok = isReturn(r) && !removed.ptr<uint8_t>()[p];
    valid.ptr<uint16_t>()[p] = ok ? 65535 : 0;
    range.ptr<uint16_t>()[p] = ok ? cv::saturate_cast<uint16_t>(r * scale) : 0;
  }
  cv::Mat range_out, valid_out;
  cv::inpaint(range, removed, range_out, radius, flags);
  cv::inpaint(valid, removed, valid_out, radius, flags);
  for (size_t p = 0; p < img->total(); ++p)
    if (removed.ptr<uint8_t>()[p])
    {
      const float v = valid_out.ptr<uint16_t>()[p] / 65535.f;
      img->ptr<float>()[p] = v >= 0.5f ? range_out.ptr<uint16_t>()[p] / scale / v : kNaN;
    }
}

// --- nearest kept pixel: cv::distanceTransform with DIST_LABEL_PIXEL labels every zero (kept) pixel
// in raster order, 1 .. n, and gives each removed pixel the label of its nearest one.
void fillNearest(cv::Mat* img, const cv::Mat& removed)
{
  cv::Mat src = (removed == 0);
  cv::bitwise_not(src, src);  // 0 at kept pixels
  cv::Mat dist, labels;
  cv::distanceTransform(src, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<int> pixel_of_label(1, -1);
  const uint8_t* m = removed.ptr<uint8_t>();
  for (int p = 0; p < static_cast<int>(img->total()); ++p)
    if (!m[p])
      pixel_of_label.push_back(p);
  cv::Mat src_img = img->clone();
  for (int p = 0; p < static_cast<int>(img->total()); ++p)
    if (m[p])
    {
      const int l = labels.ptr<int>()[p];
      img->ptr<float>()[p] = l > 0 && l < static_cast<int>(pixel_of_label.size()) ? src_img.ptr<float>()[pixel_of_label[l]] : kNaN;
    }
}

}  // namespace

std::string fillMethodName(FillMethod m)
{
  switch (m)
  {
    case FillMethod::kBorderVote: return "border_vote";
    case FillMethod::kBinningMode: return "binning_mode";
    case FillMethod::kBoundingBox: return "bounding_box";
    case FillMethod::kBoundingBoxBinning: return "bounding_box_binning";
    case FillMethod::kTelea: return "telea";
    case FillMethod::kNs: return "ns";
    case FillMethod::kNearest: return "nearest";
  }
  return "unknown";
}

std::vector<FillMethod> allFillMethods()
{
  return {FillMethod::kBorderVote, FillMethod::kBinningMode, FillMethod::kBoundingBox,
          FillMethod::kBoundingBoxBinning, FillMethod::kTelea, FillMethod::kNs, FillMethod::kNearest};
}

FillMethod parseFillMethod(const std::string& name)
{
  std::string known;
  for (FillMethod m : allFillMethods())
  {
    if (fillMethodName(m) == name)
      return m;
    known += (known.empty() ? "" : ", ") + fillMethodName(m);
  }
  throw std::invalid_argument("unknown interpolation method '" + name + "' (known: " + known + ")");
}

std::string InterpolationConfig::validate() const
{
  std::ostringstream e;
  if (min_area < 0)
    e << "min_area must be >= 0 px (got " << min_area << ")";
  else if (margin < 0 || margin > 100)
    e << "margin must be in [0, 100] px (got " << margin << ")";
  else if (!(epsilon >= 0.0 && epsilon <= 100.0))
    e << "epsilon must be in [0, 100] px (got " << epsilon << ")";
  else if (!(inpaint_radius > 0.0 && inpaint_radius <= 50.0))
    e << "inpaint_radius must be in (0, 50] px (got " << inpaint_radius << ")";
  else if (!(surface_tolerance > 0.0 && surface_tolerance < 1.0))
    e << "surface_tolerance must be in (0, 1) (got " << surface_tolerance << ")";
  else if (!(object_tolerance >= 0.0 && object_tolerance <= 100.0))
    e << "object_tolerance must be in [0, 100] m (got " << object_tolerance << ")";
  return e.str();
}

std::vector<std::string> interpolationParamNames()
{
  return {"method", "min_area", "margin", "epsilon", "inpaint_radius", "surface_tolerance", "object_tolerance",
          "extrapolate", "behind_object"};
}

void setInterpolationParam(InterpolationConfig* c, const std::string& key, const std::string& value)
{
  auto number = [&]() {
    double v = 0;
    if (!parseFinite(value, &v))
      throw std::invalid_argument("parameter '" + key + "': '" + value + "' is not a finite number");
    return v;
  };
  auto integer = [&]() {
    const double v = number();
    if (v != std::floor(v) || std::fabs(v) > 1e6)
      throw std::invalid_argument("parameter '" + key + "': '" + value + "' is not an integer");
    return static_cast<int>(v);
  };
  auto boolean = [&]() {
    if (value == "true" || value == "1")
      return true;
    if (value == "false" || value == "0")
      return false;
    throw std::invalid_argument("parameter '" + key + "': '" + value + "' is not true or false");
  };
  if (key == "method") c->method = parseFillMethod(value);
  else if (key == "min_area") c->min_area = integer();
  else if (key == "margin") c->margin = integer();
  else if (key == "epsilon") c->epsilon = number();
  else if (key == "inpaint_radius") c->inpaint_radius = number();
  else if (key == "surface_tolerance") c->surface_tolerance = number();
  else if (key == "object_tolerance") c->object_tolerance = number();
  else if (key == "extrapolate") c->extrapolate = boolean();
  else if (key == "behind_object") c->behind_object = boolean();
  else
    throw std::invalid_argument("unknown parameter '" + key + "'");
}

InterpolationConfig loadInterpolationYaml(const std::string& path, std::string* sensor)
{
  InterpolationConfig c;
  const std::map<std::string, YAML::Node> kv = loadParamFile(path);
  for (const auto& e : kv)
  {
    try
    {
      if (!e.second.IsScalar())
        throw std::invalid_argument("parameter '" + e.first + "': expected a single value");
      if (e.first == "sensor")
      {
        latticePreset(e.second.as<std::string>());  // throws naming the known sensors
        if (sensor)
          *sensor = e.second.as<std::string>();
        continue;
      }
      setInterpolationParam(&c, e.first, e.second.as<std::string>());
    }
    catch (const std::exception& ex)
    {
      throw std::invalid_argument("parameter file " + path + ", key '" + e.first + "': " + ex.what());
    }
  }
  const std::string err = c.validate();
  if (!err.empty())
    throw std::invalid_argument("parameter file " + path + ": " + err);
  return c;
}

std::string validateInterpolationInput(const cv::Mat& range, const cv::Mat& object_mask)
{
  std::ostringstream e;
  if (range.empty())
    e << "range image is empty";
  else if (range.type() != CV_32FC1)
    e << "range image must be 32FC1 (single-channel float metres), got type " << range.type() << " with "
      << range.channels() << " channel(s)";
  else if (range.cols > 16384 || range.rows > 16384)
    e << "range image is " << range.cols << " x " << range.rows << ", larger than 16384 x 16384";
  else if (object_mask.empty())
    e << "object mask is empty (no image)";
  else if (object_mask.type() != CV_8UC1)
    e << "object mask must be 8-bit single-channel, got type " << object_mask.type() << " with "
      << object_mask.channels() << " channel(s)";
  else if (object_mask.size() != range.size())
    e << "object mask is " << object_mask.cols << " x " << object_mask.rows << " but the range image is "
      << range.cols << " x " << range.rows;
  return e.str();
}

std::vector<ObjectPolygon> objectPolygons(const cv::Mat& range, const cv::Mat& object_mask,
                                          const InterpolationConfig& config, cv::Mat* removed, size_t* dropped)
{
  removed->create(object_mask.size(), CV_8UC1);  // reused when it has the size
  removed->setTo(0);
  std::vector<ObjectPolygon> out;
  if (dropped)
    *dropped = 0;
  // Contours only inside the objects' bounding rectangle (findContours copies its input with a
  // border first): the same contours, shifted back by the offset.
  const cv::Rect objects = cv::boundingRect(object_mask);
  if (objects.area() == 0)
    return out;
  std::vector<std::vector<cv::Point>> contours;
  // findContours reads any nonzero pixel as 1 and (OpenCV >= 3.2) leaves its input unchanged.
  cv::findContours(object_mask(objects), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, objects.tl());
  std::vector<std::vector<cv::Point>> kept;
  for (const auto& c : contours)
  {
    // Pixels enclosed by a contour through pixel centres (Pick: A + boundary / 2 + 1).
    const int area = static_cast<int>(std::lround(cv::contourArea(c) + c.size() / 2.0 + 1.0));
    if (area < config.min_area)
    {
      if (dropped)
        ++*dropped;
      continue;
    }
    ObjectPolygon poly;
    cv::approxPolyDP(c, poly.points, config.epsilon, true);
    poly.area = area;
    const int mg = config.margin;
    poly.box = (cv::boundingRect(c) + cv::Point(-mg, -mg) + cv::Size(2 * mg, 2 * mg)) &
               cv::Rect(0, 0, object_mask.cols, object_mask.rows);
    out.push_back(std::move(poly));
    kept.push_back(out.back().points);
  }
  cv::fillPoly(*removed, kept, cv::Scalar(255));
  // The polygon's outline itself belongs to it (fillPoly may leave a one-pixel contour open).
  cv::polylines(*removed, kept, true, cv::Scalar(255));
  if (config.margin > 0 && !out.empty())
  {
    const int k = 2 * config.margin + 1;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
    // One dilation over the union rectangle of the boxes (each box holds its polygon and margin,
    // so every pixel the dilation sets lies in a box): not a pass over the whole lattice, and one
    // call instead of one per polygon.
    cv::Rect all = out.front().box;
    for (const auto& poly : out)
      all |= poly.box;
    thread_local cv::Mat filled_tl, grown_tl;
    cv::Mat& filled = filled_tl;
    cv::Mat& grown = grown_tl;
    (*removed)(all).copyTo(filled);
    cv::dilate(filled, grown, kernel, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    grown.copyTo((*removed)(all));
  }
  std::vector<float> v;  // one buffer for all polygons
  for (auto& poly : out)
  {
    v.clear();
    for (int y = poly.box.y; y < poly.box.br().y; ++y)
    {
      const uint8_t* om = object_mask.ptr<uint8_t>(y);
      const float* rr = range.ptr<float>(y);
      for (int x = poly.box.x; x < poly.box.br().x; ++x)
        if (om[x] && isReturn(rr[x]))
          v.push_back(rr[x]);
    }
    if (v.empty())
      poly.range = kNaN;
    else
    {
      std::nth_element(v.begin(), v.begin() + v.size() / 10, v.end());
      poly.range = v[v.size() / 10];
    }
  }
  return out;
}

namespace
{
// fillHoles with the runs of the removed pixels already known (border_vote walks them).
void fillHolesOnRuns(cv::Mat* image, const cv::Mat& removed, const cv::Mat& object_range,
                     const InterpolationConfig& config, const std::vector<Run>& runs)
{
  switch (config.method)
  {
    case FillMethod::kBorderVote: fillBorderVote(image, removed, object_range, config, runs); break;
    case FillMethod::kBinningMode: fillBinningMode(image, removed, object_range); break;
    case FillMethod::kBoundingBox: fillBoundingBox(image, removed); break;
    // The paper's comparison: the same binning-based mode interpolation, on the boxes' holes.
    case FillMethod::kBoundingBoxBinning: fillBinningMode(image, removed, object_range); break;
    case FillMethod::kTelea: fillInpaint(image, removed, config.inpaint_radius, cv::INPAINT_TELEA); break;
    case FillMethod::kNs: fillInpaint(image, removed, config.inpaint_radius, cv::INPAINT_NS); break;
    case FillMethod::kNearest: fillNearest(image, removed); break;
  }
}
}  // namespace

void fillHoles(cv::Mat* image, const cv::Mat& removed, const cv::Mat& object_range, const SphericalProjection& proj,
               const InterpolationConfig& config)
{
  thread_local std::vector<Run> runs_tl;
  std::vector<Run>& runs = runs_tl;
  runs.clear();
  if (config.method == FillMethod::kBorderVote)
    removedRuns(removed, cv::Rect(0, 0, removed.cols, removed.rows), &runs);
  fillHolesOnRuns(image, removed, object_range, config, runs);
}

InterpolationResult interpolateBackground(const cv::Mat& range, const cv::Mat& object_mask,
                                          const SphericalProjection& proj, const InterpolationConfig& config)
{
  InterpolationResult res;
  interpolateBackground(range, object_mask, proj, config, &res);
  return res;
}

void interpolateBackground(const cv::Mat& range, const cv::Mat& object_mask, const SphericalProjection& proj,
                           const InterpolationConfig& config, InterpolationResult* out)
{
  const std::string bad_config = config.validate();
  if (!bad_config.empty())
    throw std::invalid_argument("interpolation: " + bad_config);
  // The image and mask buffers are kept (reused when the size fits: no lattice-sized allocation,
  // no fresh pages to fault in); everything else starts anew.
  InterpolationResult& res = *out;
  res.polygons.clear();
  res.removed_pixels = res.filled_pixels = res.no_return_pixels = res.dropped_contours = 0;
  res.warnings.clear();
  const std::string bad = validateInterpolationInput(range, object_mask);
  if (!bad.empty())
  {
    if (!range.empty() && range.type() == CV_32FC1)
      range.copyTo(res.image);
    else
      res.image.release();
    res.removed.release();
    res.warnings.push_back(bad + ": output unchanged");
    return;
  }
  if (proj.width() != range.cols || proj.height() != range.rows)
    throw std::invalid_argument("interpolation: the lattice is " + std::to_string(proj.width()) + " x " +
                                std::to_string(proj.height()) + " but the image " + std::to_string(range.cols) +
                                " x " + std::to_string(range.rows));
  // The output starts as a copy of the input; the same pass counts what is not a range (branch
  // free, so that the compiler vectorises it): a value that is neither NaN nor a return is <= 0 or
  // +Inf (NaN fails both comparisons). 32-bit counters: images are < 2^28 px.
  res.image.create(range.size(), CV_32FC1);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  uint32_t odd = 0, nan = 0;
  for (int y = 0; y < range.rows; ++y)
  {
    const float* src = range.ptr<float>(y);
    float* dst = res.image.ptr<float>(y);
    for (int x = 0; x < range.cols; ++x)
    {
      const float r = src[x];
      dst[x] = r;
      odd += static_cast<uint32_t>((r <= 0.f) | (r == kInf));
      nan += static_cast<uint32_t>(r != r);
    }
  }
  res.polygons = objectPolygons(range, object_mask, config, &res.removed, &res.dropped_contours);
  if (config.method == FillMethod::kBoundingBox || config.method == FillMethod::kBoundingBoxBinning)
  {
    res.removed.setTo(0);
    for (const auto& poly : res.polygons)
      res.removed(poly.box).setTo(255);
  }
  // Every removed pixel lies in a polygon's box: the passes below walk the runs of removed
  // pixels inside the boxes' union, not the lattice.
  cv::Rect roi;
  for (const auto& poly : res.polygons)
    roi |= poly.box;
  thread_local std::vector<Run> runs_tl;
  std::vector<Run>& runs = runs_tl;  // one TLS lookup
  removedRuns(res.removed, roi, &runs);
  for (const Run& r : runs)
    res.removed_pixels += static_cast<size_t>(r.x1 - r.x0);
  if (res.removed_pixels == 0)
    return;
  if (res.removed_pixels == range.total())
  {
    res.warnings.push_back("the removed region covers the whole image: nothing to fill from, output unchanged");
    return;
  }
  // Anything that is not a range (Inf, <= 0) must read as no return: then the fill works on a
  // sanitised copy and only the removed pixels are copied back, so the others stay bit-identical
  // to the input. Without such values it fills the output in place (every method writes removed
  // pixels only).
  const size_t total = range.total();
  // Kept pixels with a return: all returns less those in the removed region.
  size_t removed_returns = 0;
  for (const Run& r : runs)
    for (const float *v = range.ptr<float>(r.y) + r.x0, *e = v + (r.x1 - r.x0); v < e; ++v)
      removed_returns += isReturn(*v);
  const bool kept_returns = total - odd - nan > removed_returns;
  cv::Mat work = res.image;
  if (odd)
  {
    res.warnings.push_back(std::to_string(odd) + " pixel(s) of the range image are Inf or <= 0: read as no return");
    work = range.clone();
    for (size_t p = 0; p < total; ++p)
    {
      float& r = work.ptr<float>()[p];
      if (!std::isnan(r) && !isReturn(r))
        r = kNaN;
    }
  }
  if (!kept_returns)
    res.warnings.push_back("no kept pixel has a return: the removed region is left as no return");
  // The removed object's value per pixel: what the input holds there (the object's surface, or the
  // background itself on the margin's rim), else the polygon's range. Whatever the input shows at a
  // pixel hides everything nearer, so the surface behind cannot be nearer than that. Only removed
  // pixels are read, and all of them lie in the polygons' boxes: a per-thread buffer, not cleared.
  thread_local cv::Mat object_range_tl;
  cv::Mat& object_range = object_range_tl;
  object_range.create(range.size(), CV_32F);
  for (const auto& poly : res.polygons)
  {
    for (int y = poly.box.y; y < poly.box.br().y; ++y)
    {
      float* o = object_range.ptr<float>(y);
      const uint8_t* mr = res.removed.ptr<uint8_t>(y);
      const float* wr = work.ptr<float>(y);
      for (int x = poly.box.x; x < poly.box.br().x; ++x)
        if (mr[x])
        {
          const float v = wr[x];
          o[x] = isReturn(v) ? v : poly.range;
        }
    }
  }
  fillHolesOnRuns(&work, res.removed, object_range, config, runs);
  // Back into the output (a no-op copy when the fill worked in place) and counted: removed pixels only.
  float* outp = res.image.ptr<float>();
  const float* wp = work.ptr<float>();
  for (const Run& r : runs)
    for (size_t p = static_cast<size_t>(r.y) * range.cols + r.x0, e = p + (r.x1 - r.x0); p < e; ++p)
    {
      const float v = wp[p];
      outp[p] = v;
      isReturn(v) ? ++res.filled_pixels : ++res.no_return_pixels;
    }
}

LatticeSpec latticeForImage(int width, int height)
{
  for (const std::string& name : latticePresetNames())
  {
    const LatticeSpec s = latticePreset(name);
    if (s.width == width && s.height == height)
      return s;
  }
  return makeLattice("image", width / 8.5, height / 8.5, width, height);
}

std::string paintPixelBox(const LatticeBox& box, cv::Mat* mask)
{
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.width) || !std::isfinite(box.height))
    return "box has a NaN or Inf coordinate";
  if (!(box.width > 0.0 && box.height > 0.0))
    return "box has a non-positive size";
  const double x0 = std::max(0.0, std::floor(box.x)), y0 = std::max(0.0, std::floor(box.y));
  const double x1 = std::min<double>(mask->cols, std::ceil(box.x + box.width));
  const double y1 = std::min<double>(mask->rows, std::ceil(box.y + box.height));
  if (x1 <= x0 || y1 <= y0)
    return "box lies outside the lattice";
  (*mask)(cv::Rect(static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0), static_cast<int>(y1 - y0)))
      .setTo(255);
  return "";
}

std::string paintBox3d(const SphericalProjection& proj, const double center[3], const double size[3],
                       const double q[4], cv::Mat* mask)
{
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(center[i]) || !std::isfinite(size[i]))
      return "3D box has a NaN or Inf centre or size";
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(q[i]))
      return "3D box has a NaN or Inf orientation";
  if (!(size[0] > 0 && size[1] > 0 && size[2] > 0))
    return "3D box has a non-positive size";
  const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (quat.norm() < 1e-6)
    return "3D box orientation is a zero quaternion";
  const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
  // The corners' pixel rectangle, in continuous lattice coordinates (no wrap: the lattices are < 360 deg).
  const LatticeSpec& s = proj.spec();
  const double az_scale = s.width / (s.azimuth_max - s.azimuth_min);
  const double el_scale = s.height / (s.elevation_max - s.elevation_min);
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  for (int k = 0; k < 8; ++k)
  {
    const Eigen::Vector3d local((k & 1 ? 0.5 : -0.5) * size[0], (k & 2 ? 0.5 : -0.5) * size[1],
                                (k & 4 ? 0.5 : -0.5) * size[2]);
    const Eigen::Vector3d p = Eigen::Vector3d(center[0], center[1], center[2]) + R * local;
    if (p.x() <= 0.0)
      return "3D box reaches behind the sensor";
    const double az = std::atan2(p.y(), p.x()), el = std::atan2(p.z(), std::hypot(p.x(), p.y()));
    const double u = (s.azimuth_max - az) * az_scale, v = (s.elevation_max - el) * el_scale;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const std::string why = paintPixelBox(LatticeBox{u0, v0, u1 - u0, v1 - v0}, mask);
  return why.empty() ? why : "3D box: " + why;
}

FillScore scoreFill(const cv::Mat& filled, const cv::Mat& truth, const cv::Mat& region)
{
  if (filled.type() != CV_32FC1 || truth.type() != CV_32FC1 || region.type() != CV_8UC1 ||
      filled.size() != truth.size() || region.size() != truth.size())
    throw std::invalid_argument("scoreFill: needs a 32FC1 fill and truth and an 8UC1 region of one size");
  FillScore s;
  for (size_t p = 0; p < truth.total(); ++p)
    if (isReturn(truth.ptr<float>()[p]))
      s.peak = std::max<double>(s.peak, truth.ptr<float>()[p]);
  const double L = s.peak > 0 ? s.peak : 1.0;
  // SSIM maps (Wang et al. 2004), no return as 0 m.
  cv::Mat a(truth.size(), CV_64F), b(truth.size(), CV_64F);
  for (size_t p = 0; p < truth.total(); ++p)
  {
    const float fa = filled.ptr<float>()[p], fb = truth.ptr<float>()[p];
    a.ptr<double>()[p] = isReturn(fa) ? fa : 0.0;
    b.ptr<double>()[p] = isReturn(fb) ? fb : 0.0;
  }
  auto blur = [](const cv::Mat& m) {
    cv::Mat o;
    cv::GaussianBlur(m, o, cv::Size(11, 11), 1.5);
    return o;
  };
  const cv::Mat ma = blur(a), mb = blur(b);
  const cv::Mat saa = blur(a.mul(a)) - ma.mul(ma), sbb = blur(b.mul(b)) - mb.mul(mb), sab = blur(a.mul(b)) - ma.mul(mb);
  const double C1 = (0.01 * L) * (0.01 * L), C2 = (0.03 * L) * (0.03 * L);
  double sum_abs = 0, sum_sq = 0, ssim = 0;
  size_t within = 0, agree = 0;
  for (size_t p = 0; p < truth.total(); ++p)
  {
    if (!region.ptr<uint8_t>()[p])
      continue;
    ++s.pixels;
    const float f = filled.ptr<float>()[p], t = truth.ptr<float>()[p];
    const double mua = ma.ptr<double>()[p], mub = mb.ptr<double>()[p];
    ssim += ((2 * mua * mub + C1) * (2 * sab.ptr<double>()[p] + C2)) /
            ((mua * mua + mub * mub + C1) * (saa.ptr<double>()[p] + sbb.ptr<double>()[p] + C2));
    if (isReturn(f) == isReturn(t))
      ++agree;
    if (isReturn(f) && isReturn(t))
    {
      const double e = std::fabs(static_cast<double>(f) - t);
      sum_abs += e, sum_sq += e * e, ++s.both_return;
      within += e <= 0.05;
    }
  }
  if (s.pixels)
  {
    s.ssim = ssim / s.pixels;
    s.return_agreement = static_cast<double>(agree) / s.pixels;
  }
  if (s.both_return)
  {
    s.mae = sum_abs / s.both_return;
    s.rmse = std::sqrt(sum_sq / s.both_return);
    s.within_5cm = static_cast<double>(within) / s.both_return;
  }
  s.psnr = s.rmse > 0 ? 20.0 * std::log10(L / s.rmse) : std::numeric_limits<double>::infinity();
  return s;
}

ObjectMemory::ObjectMemory(int width, int height) : width_(width), height_(height)
{
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("ObjectMemory: non-positive size");
  reset();
}

void ObjectMemory::reset()
{
  last_t_ = -std::numeric_limits<double>::infinity();
  last_seen_.assign(static_cast<size_t>(width_) * height_, -std::numeric_limits<double>::infinity());
  hits_.assign(static_cast<size_t>(width_) * height_, 0);
  range_.assign(static_cast<size_t>(width_) * height_, std::numeric_limits<float>::quiet_NaN());
}

size_t ObjectMemory::add(const std::vector<int32_t>& pixels, double t)
{
  return addImpl(pixels, nullptr, t);
}

size_t ObjectMemory::add(const std::vector<int32_t>& pixels, const std::vector<float>& ranges, double t)
{
  if (ranges.size() != pixels.size())
    throw std::invalid_argument("ObjectMemory::add: " + std::to_string(ranges.size()) + " ranges for " +
                                std::to_string(pixels.size()) + " pixels");
  return addImpl(pixels, ranges.data(), t);
}

size_t ObjectMemory::addImpl(const std::vector<int32_t>& pixels, const float* ranges, double t)
{
  if (!std::isfinite(t))
    return pixels.size();
  if (t < last_t_)
    reset();
  last_t_ = t;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  size_t skipped = 0;
  for (size_t i = 0; i < pixels.size(); ++i)
  {
    const int32_t p = pixels[i];
    if (p < 0 || p >= width_ * height_)
    {
      ++skipped;
      continue;
    }
    const float r = ranges && std::isfinite(ranges[i]) && ranges[i] > 0.0f ? ranges[i] : nan;
    if (t - last_seen_[p] > memory_)
      hits_[p] = 0;
    if (last_seen_[p] != t)  // first point of this frame in the pixel: one hit, its range
    {
      if (hits_[p] < 65535)
        ++hits_[p];
      range_[p] = r;
    }
    else if (!std::isnan(r) && !(r >= range_[p]))  // several points of one frame: the nearest known
      range_[p] = r;
    last_seen_[p] = t;
  }
  return skipped;
}

cv::Mat ObjectMemory::mask(double now, int min_hits) const
{
  cv::Mat m(height_, width_, CV_8UC1);
  uint8_t* d = m.ptr<uint8_t>();
  for (size_t p = 0; p < last_seen_.size(); ++p)
    d[p] = (now - last_seen_[p] <= memory_ && hits_[p] >= min_hits) ? 255 : 0;
  return m;
}

cv::Mat ObjectMemory::mask(double now, int min_hits, const cv::Mat& model, double behind_tolerance) const
{
  if (model.type() != CV_32FC1 || model.cols != width_ || model.rows != height_)
    throw std::invalid_argument("ObjectMemory::mask: the model must be CV_32FC1 of " + std::to_string(width_) +
                                " x " + std::to_string(height_));
  if (!(behind_tolerance >= 0.0) || !std::isfinite(behind_tolerance))
    throw std::invalid_argument("ObjectMemory::mask: behind_tolerance must be finite and >= 0");
  cv::Mat m = mask(now, min_hits);
  const float tol = static_cast<float>(behind_tolerance);
  for (int y = 0; y < height_; ++y)
  {
    uint8_t* d = m.ptr<uint8_t>(y);
    const float* b = model.ptr<float>(y);
    const float* r = range_.data() + static_cast<size_t>(y) * width_;
    for (int x = 0; x < width_; ++x)
      // NaN model or range: the comparison is false, the pixel stays as it is.
      if (d[x] && std::isfinite(b[x]) && b[x] > r[x] + tol)
        d[x] = 0;
  }
  return m;
}

}  // namespace livox_surveillance
