// The contact tracker (contact_tracker.h): blocks of samples summarised by their torques' second
// moments, every candidate point scored on every block in closed form, the work spread over the
// samples of the next block.
#include "proprio/localization/contact_tracker.h"

#include "core/util/option_check.h"
#include "proprio/core/error.h"
#include "surface_impl.h"
#include "tracker_kernels.h"

namespace proprio {

namespace {

using Mat3 = Eigen::Matrix3d;
using LinkMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxDof, 3>;

Mat3 skew(const Vec3& p) {
  Mat3 S;
  S << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  return S;
}

void requireFinitePositive(const char* field, double v) {
  if (!(std::isfinite(v) && v > 0.0))
    throw Error(std::string("contact tracker: ") + field + " must be finite and > 0, got " +
                std::to_string(v));
}
void requireFiniteNonNegative(const char* field, double v) {
  if (!(std::isfinite(v) && v >= 0.0))
    throw Error(std::string("contact tracker: ") + field + " must be finite and >= 0, got " +
                std::to_string(v));
}

}  // namespace

void checkOptions(const ContactTrackerOptions& o) {
  requireFinitePositive("grid_spacing_m", o.grid_spacing_m);
  requireFinitePositive("block_s", o.block_s);
  requireFinitePositive("correlation_s", o.correlation_s);
  requireFinitePositive("temperature", o.temperature);
  requireFiniteNonNegative("temperature_rate", o.temperature_rate);
  detail::requireIn("contact tracker", "link_set_mass", o.link_set_mass, 0.0, 1.0, true);
  requireFinitePositive("ambiguous_sd_m", o.ambiguous_sd_m);
  requireFiniteNonNegative("friction", o.friction);
  requireFiniteNonNegative("occam_nats", o.occam_nats);
  requireFiniteNonNegative("force_scale_n", o.force_scale_n);
  requireFiniteNonNegative("min_joint_noise_nm", o.min_joint_noise_nm);
  requireFiniteNonNegative("relative_noise", o.relative_noise);
}

ContactTrackerOptions trackerOptions(const LocalizerOptions& shared) {
  ContactTrackerOptions o;
  o.force_scale_n = shared.surface.force_scale_n;
  o.min_joint_noise_nm = shared.noise.min_joint_nm;
  o.relative_noise = shared.noise.relative;
  return o;
}

struct ContactTracker::Impl {
  // One candidate: its link, capsule and (t, θ) on it, its point and outward normal in the link
  // frame.
  struct Candidate {
    int link;
    int surface;
    double t, theta;
    Vec3 p_L, n_L;
  };
  // A stretch of samples (a block, or a segment of blocks at one pose) as each link sees it,
  // whitened: the 3 × 3 products of A = D Jvᵀ R and B = D Jwᵀ R (τ̃ = (A + B [p]×) F_L for a
  // link-frame force at p), with the stretch's second moment S̃ = Σ τ̃τ̃ᵀ between them, and
  // with its mean m̃ (tracker_kernels.h).
  struct Block {
    std::array<localization::TrackerProducts, kMaxDof + 1> link;
    double tr_s = 0.0;    // tr S̃
    double n = 0.0;       // samples
    double weight = 0.0;  // independent samples per sample: 1 / n_corr
  };
  // Raw sums of a stretch: Σ ττᵀ, Σ τ, Σ q and the count.
  struct Sums {
    JointMatrix S;
    JointVector tau, q;
    int n = 0;
    void reset(int dof) {
      S.setZero(dof, dof);
      tau.setZero(dof);
      q.setZero(dof);
      n = 0;
    }
    void add(const Sums& o) {
      S += o.S;
      tau += o.tau;
      q += o.q;
      n += o.n;
    }
  };
  // A segment is closed when a block's mean pose is this far from its first block's (rad), or
  // when it holds this many blocks.
  static constexpr double kSegmentDq = 0.02;
  static constexpr int kSegmentBlocks = 50;
  static constexpr size_t kMaxSegments = 64;
  // Iterations of the cone-constrained mean force.
  static constexpr int kConeIterations = 10;
  // A candidate contends while its χ² is within this many temperatures of the least (weight
  // above e⁻¹⁰).
  static constexpr double kContention = 20.0;

  RobotModel model;
  ContactTrackerOptions o;
  Dynamics dyn;
  Skeleton skel;
  int dof;
  std::vector<CapsuleSurface> surfaces;
  std::vector<Candidate> candidates;
  std::array<std::vector<double>, 3> cand_p, cand_n;  // their points and normals by coordinate
  // Each candidate's χ² through the blocks scored so far; through the block being scored (its
  // candidates so far); that block's scores.
  std::vector<double> cost, cost_next, pending;
  // The block's contenders (by candidate) and their exact scores; the next block's, recorded.
  std::vector<size_t> contenders, recorded;
  std::vector<double> contender_score;
  size_t n_contenders = 0, next_contender = 0, n_recorded = 0;
  JointVector noise;    // quiet noise per joint, floored
  double lambda = 0.0;  // force prior 1 / σ_F², in χ² per N²

  Sums block_sums, segment_sums;
  JointVector segment_q0;
  int segment_blocks = 0;
  int block_samples = 20;
  double weight_per_sample = 1.0;
  // The block being scored, and how far.
  Block scoring;
  bool scoring_active = false;
  size_t next_candidate = 0, chunk = 1;
  int blocks_scored = 0;
  double independent = 0.0;                  // independent samples in the blocks scored
  double cost_min = 0.0;                     // the least cost[] after the blocks scored so far
  double next_min = 0.0;                     // the least cost_next[] so far
  size_t best_candidate = 0, next_best = 0;  // where cost_min and next_min are
  // Closed segments, and the open one summarised when an estimate needs it.
  std::vector<Block> segments;
  size_t n_segments = 0;
  PointJacobian Jv, Jw, Jp;
  std::vector<double> weights;  // scratch of estimate()
  // The known contact projected out of every block (link 0: none), and the blocks' records.
  int known_link = 0;
  Vec3 known_p_L = Vec3::Zero();
  std::vector<BlockRecord> history;

  Impl(const RobotModel& m, const ContactTrackerOptions& opt)
      : model(m), o(opt), dyn(m), skel(m), dof(m.dof()) {
    checkOptions(opt);
    std::vector<GridPoint> grid;
    buildSurfaceGrid(m, o.grid_spacing_m, surfaces, grid);
    candidates.reserve(grid.size());
    for (const GridPoint& g : grid)
      candidates.push_back(
          {surfaces[static_cast<size_t>(g.surface)].link, g.surface, g.t, g.theta, g.p_L, g.n_L});
    for (int c = 0; c < 3; ++c) {
      auto& pc = cand_p[static_cast<size_t>(c)];
      auto& nc = cand_n[static_cast<size_t>(c)];
      for (const Candidate& cand : candidates) {
        pc.push_back(cand.p_L[c]);
        nc.push_back(cand.n_L[c]);
      }
    }
    cost.assign(candidates.size(), 0.0);
    cost_next.assign(candidates.size(), 0.0);
    pending.assign(candidates.size(), 0.0);
    contenders.assign(candidates.size(), 0);
    recorded.assign(candidates.size(), 0);
    contender_score.assign(candidates.size(), 0.0);
    weights.assign(candidates.size(), 0.0);
    segments.resize(kMaxSegments + 1);  // + the open one
    noise = JointVector::Constant(dof, std::max(o.min_joint_noise_nm, 1e-3));
    lambda = o.force_scale_n > 0.0 ? 1.0 / (o.force_scale_n * o.force_scale_n) : 0.0;
    segment_q0.setZero(dof);
    history.reserve(kHistoryBlocks);
    start(1000.0);
  }

  void start(double rate_hz) {
    const double rate = std::isfinite(rate_hz) && rate_hz > 0.0 ? rate_hz : 1000.0;
    block_samples = std::max(1, static_cast<int>(std::lround(o.block_s * rate)));
    weight_per_sample = std::min(1.0, 1.0 / (o.correlation_s * rate));
    chunk = (candidates.size() + static_cast<size_t>(block_samples) - 1) /
            static_cast<size_t>(block_samples);
    std::fill(cost.begin(), cost.end(), 0.0);
    block_sums.reset(dof);
    segment_sums.reset(dof);
    segment_blocks = 0;
    n_segments = 0;
    scoring_active = false;
    next_candidate = 0;
    n_contenders = next_contender = n_recorded = 0;
    blocks_scored = 0;
    independent = 0.0;
    cost_min = 0.0;
    history.clear();
  }

  // The posterior's temperature after the blocks scored so far (ContactTrackerOptions).
  double temperature() const {
    if (o.temperature_rate <= 0.0) return o.temperature;
    return std::clamp(o.temperature_rate * independent, std::min(1.0, o.temperature),
                      o.temperature);
  }

  // A stretch's whitening (the quiet noise and a part of its RMS torque), with the known
  // contact's column space projected out, and per-link products at its mean pose.
  void summarize(const Sums& sums, Block& out) {
    const double n = sums.n;
    JointVector d(dof);
    for (int j = 0; j < dof; ++j) {
      const double rms2 = sums.S(j, j) / n;
      d[j] = 1.0 / std::sqrt(noise[j] * noise[j] + o.relative_noise * o.relative_noise * rms2);
    }
    dyn.updateKinematics(JointVector(sums.q / n));
    JointMatrix W = d.asDiagonal();
    if (known_link > 0) {
      // W = (I − G (GᵀG)⁻¹ Gᵀ) D for the known point's whitened G = D (Jvᵀ R + Jwᵀ R [p]×): what
      // a force there explains is taken out, the rest is left for the other contact.
      dyn.linkJacobians(known_link, Jv, Jw);
      const Mat3 R = dyn.linkRotation(known_link);
      const LinkMatrix G =
          d.asDiagonal() * (Jv.transpose() * R + Jw.transpose() * R * skew(known_p_L));
      const Mat3 H = G.transpose() * G + 1e-12 * Mat3::Identity();
      JointMatrix proj = -G * H.inverse() * G.transpose();
      proj.diagonal().array() += 1.0;
      W = proj * d.asDiagonal();
    }
    const JointMatrix St = W * sums.S * W.transpose();
    const JointVector mt = W * (sums.tau / n);
    out.tr_s = St.trace();
    out.n = n;
    out.weight = weight_per_sample;
    for (int k = 1; k <= dof; ++k) {
      dyn.linkJacobians(k, Jv, Jw);
      const Mat3 R = dyn.linkRotation(k);
      const LinkMatrix A = W * (Jv.transpose() * R);
      const LinkMatrix B = W * (Jw.transpose() * R);
      const LinkMatrix SA = St * A, SB = St * B;
      localization::TrackerProducts& L = out.link[static_cast<size_t>(k)];
      products(A, A, B, B, L.plain);
      products(A, SA, B, SB, L.moment);
      const Vec3 am = A.transpose() * mt, bm = B.transpose() * mt;
      for (int c = 0; c < 3; ++c) {
        L.am[c] = am[c];
        L.bm[c] = bm[c];
      }
    }
  }

  // The parts of G = A + B [p]×'s products Aᵀ·A2, Aᵀ·B2, Bᵀ·B2 (A2 = A, B2 = B for GᵀG; S̃A,
  // S̃B for GᵀS̃G).
  static void products(const LinkMatrix& A, const LinkMatrix& A2, const LinkMatrix& B,
                       const LinkMatrix& B2, localization::SkewGramParts& out) {
    localization::packSkewGramParts(Mat3(A.transpose() * A2), Mat3(A.transpose() * B2),
                                    Mat3(B.transpose() * B2), out);
  }

  // Closes the block in progress: scoring on the grid begins, and the block joins its segment.
  void closeBlock() {
    if (scoring_active) finishScoring();
    summarize(block_sums, scoring);
    // The least χ² after this block is at most the present least's candidate's: from it, the
    // contenders recorded while the grid is scored are about those of the end.
    next_min = std::numeric_limits<double>::infinity();
    if (blocks_scored > 0) {
      const Candidate& c = candidates[best_candidate];
      next_min = cost[best_candidate] + score(scoring, c.link, c.p_L, c.n_L);
      next_best = best_candidate;
    }
    scoring_active = true;
    next_candidate = 0;
    // A new segment where the pose moved on (or the segment is long); with every segment used,
    // the last one takes the rest.
    const JointVector q = block_sums.q / block_sums.n;
    if (segment_blocks > 0 && n_segments < kMaxSegments &&
        ((q - segment_q0).cwiseAbs().maxCoeff() > kSegmentDq || segment_blocks >= kSegmentBlocks))
      closeSegment();
    if (segment_blocks == 0) segment_q0 = q;
    segment_sums.add(block_sums);
    ++segment_blocks;
    block_sums.reset(dof);
  }

  void closeSegment() {
    summarize(segment_sums, segments[n_segments++]);
    segment_sums.reset(dof);
    segment_blocks = 0;
  }

  // The numbers a block's χ² at a point needs besides the link's products.
  localization::TrackerBlockScalars scalars(const Block& b) const {
    return {b.tr_s, b.n, b.weight, lambda + 1e-12, o.friction};
  }

  // χ² of a point p of `link` on a block, in independent samples: every sample's best force
  // (ridge λ) in closed form from the second moments, plus what the block's mean force costs
  // when it must lie in the friction cone (tracker_kernels.h).
  double score(const Block& b, int link, const Vec3& p, const Vec3& n_L) const {
    return localization::trackerScoreExact(b.link[static_cast<size_t>(link)], scalars(b), p.x(),
                                           p.y(), p.z(), n_L.x(), n_L.y(), n_L.z(),
                                           kConeIterations);
  }

  // χ² of a point over every segment (the open one summarised in segments[n_segments]).
  double segmentCost(int link, const Vec3& p_L, const Vec3& n_L, size_t count) const {
    double c = 0.0;
    for (size_t i = 0; i < count; ++i) c += score(segments[i], link, p_L, n_L);
    return c;
  }

  // Link k's best point over the segments [0, count): up to kSeeds of its best grid points,
  // each 3 spacings from the ones before, refined by compass search on their capsule.
  void refineLink(int k, double c_min, double inv_2t, size_t count, double& best, Vec3& p_L,
                  Vec3& n_L) {
    constexpr int kSeeds = 6;
    const size_t nc = candidates.size();
    std::array<size_t, kSeeds> seeds{};
    int n_seeds = 0;
    for (int s = 0; s < kSeeds; ++s) {
      double best_c = std::numeric_limits<double>::infinity();
      size_t pick = nc;
      for (size_t i = 0; i < nc; ++i) {
        const Candidate& c = candidates[i];
        if (c.link != k || !(cost[i] < best_c) || (cost[i] - c_min) * inv_2t > 40.0) continue;
        bool near = false;
        for (int j = 0; j < n_seeds && !near; ++j)
          near = (candidates[seeds[static_cast<size_t>(j)]].p_L - c.p_L).norm() <
                 3.0 * o.grid_spacing_m;
        if (near) continue;
        best_c = cost[i];
        pick = i;
      }
      if (pick == nc) break;
      seeds[static_cast<size_t>(n_seeds++)] = pick;
    }
    for (int s = 0; s < n_seeds; ++s) {
      const Candidate& c = candidates[seeds[static_cast<size_t>(s)]];
      const CapsuleSurface& surf = surfaces[static_cast<size_t>(c.surface)];
      double t = c.t, theta = c.theta;
      double value = segmentCost(k, c.p_L, c.n_L, count);
      compassSearch(
          surf, 0.5 * o.grid_spacing_m, 5e-4,
          eachPoint([&](const Vec3& p, const Vec3& n) { return segmentCost(k, p, n, count); }), t,
          theta, value);
      if (!(value < best)) continue;
      surf.at(t, theta, p_L, n_L);
      best = value;
    }
  }

  // The point's spread: each other link's refined point by its probability, and within the
  // link the grid's posterior around the point (`weights` from estimate()), m.
  double spread(const ContactEstimate& est, int link, const Vec3& p_L,
                const std::array<Vec3, kMaxDof + 1>& refined_p) const {
    double sum = 0.0, within = 0.0, within_w = 0.0;
    for (int k = 1; k <= dof; ++k) {
      const auto kk = static_cast<size_t>(k);
      if (k == link || est.link_probability[kk - 1] <= 0.0) continue;
      const Vec3 p = dyn.linkPosition(k) + dyn.linkRotation(k) * refined_p[kk];
      sum += est.link_probability[kk - 1] * (p - est.point).squaredNorm();
    }
    for (size_t i = 0; i < candidates.size(); ++i) {
      const Candidate& c = candidates[i];
      if (c.link != link || weights[i] <= 1e-9) continue;
      within += weights[i] * (c.p_L - p_L).squaredNorm();
      within_w += weights[i];
    }
    if (within_w > 0.0)
      sum += est.link_probability[static_cast<size_t>(link - 1)] * within / within_w;
    return std::sqrt(sum);
  }

  // The force at a point of link k (base frame), fitted to tau (whitened as a block is, with
  // the prior's ridge) and moved into the cone about the inward normal; its relative residual.
  double fitForce(int k, const Vec3& p_W, const Vec3& inward_W, const JointVector& tau, Vec3& F) {
    JointVector d(dof);
    for (int j = 0; j < dof; ++j)
      d[j] = 1.0 /
             std::sqrt(noise[j] * noise[j] + o.relative_noise * o.relative_noise * tau[j] * tau[j]);
    dyn.pointJacobianWorld(k, p_W, Jp);
    const PointJacobian Jd = Jp * d.asDiagonal();
    const Mat3 H = Jd * Jd.transpose() + (lambda + 1e-12) * Mat3::Identity();
    F = H.inverse() * (Jd * d.cwiseProduct(tau));
    intoCone(F, inward_W, o.friction);
    const double tn = tau.norm();
    return tn > 0.0 ? (tau - Jp.transpose() * F).norm() / tn : 1.0;
  }

  // Scores the next `count` candidates of the block in progress, and the same share of its
  // contenders. Every candidate gets the mean force's projection into the cone (an upper bound
  // of the cone's best), vectorized over each run of one link's candidates; the contenders
  // (weight above e⁻¹⁰ before this block; none on the first) also get the cone's best mean
  // force, spread over the block's samples like the grid, and count when the block ends.
  void scoreSome(size_t count) {
    const size_t nc = candidates.size();
    const size_t end = std::min(nc, next_candidate + count);
    const localization::TrackerBlockScalars b = scalars(scoring);
    const localization::TrackerPoints points{
        {cand_p[0].data(), cand_p[1].data(), cand_p[2].data()},
        {cand_n[0].data(), cand_n[1].data(), cand_n[2].data()}};
    for (size_t i = next_candidate; i < end;) {
      const int link = candidates[i].link;
      size_t run = i + 1;
      while (run < end && candidates[run].link == link) ++run;
      localization::trackerScores(scoring.link[static_cast<size_t>(link)], b, points, i, run,
                                  pending.data());
      i = run;
    }
    // The next block's contenders among the others: those within contention of the least χ² so
    // far (a superset: the least only falls), kept for the check when this block ends.
    const double contention = kContention * o.temperature;
    for (size_t i = next_candidate; i < end; ++i) {
      cost_next[i] = cost[i] + pending[i];
      if (cost_next[i] < next_min) {
        next_min = cost_next[i];
        next_best = i;
      }
      const bool contender = blocks_scored > 0 && cost[i] - cost_min < contention;
      if (!contender && cost_next[i] - next_min < contention) recorded[n_recorded++] = i;
    }
    next_candidate = end;
    const size_t exact_end = (n_contenders * end + nc - 1) / nc;
    for (size_t j = next_contender; j < exact_end; ++j) {
      const Candidate& c = candidates[contenders[j]];
      contender_score[j] = score(scoring, c.link, c.p_L, c.n_L);
    }
    next_contender = exact_end;
    if (next_candidate == nc) endBlock();
  }

  // The block's contenders' exact scores replace their bounds; the block counts from here on
  // (estimate() reads cost); the next block's contenders.
  void endBlock() {
    const double contention = kContention * o.temperature;
    bool above_bound = false;  // a projected gradient's end above its start
    for (size_t j = 0; j < n_contenders; ++j) {
      const size_t i = contenders[j];
      const double v = cost[i] + contender_score[j];
      above_bound = above_bound || v > cost_next[i];
      cost_next[i] = v;
      if (v < next_min) {
        next_min = v;
        next_best = i;
      }
    }
    if (above_bound) {
      next_best = static_cast<size_t>(std::min_element(cost_next.begin(), cost_next.end()) -
                                      cost_next.begin());
      next_min = cost_next[next_best];
    }
    cost.swap(cost_next);
    cost_min = next_min;
    best_candidate = next_best;
    // The next block's contenders: this block's and the recorded ones still within contention;
    // every candidate checked where a contender's exact score came out above its bound (the
    // least may then be above the one the recording went by).
    size_t n = 0;
    if (above_bound) {
      for (size_t i = 0; i < cost.size(); ++i)
        if (cost[i] - cost_min < contention) contenders[n++] = i;
    } else {
      for (size_t j = 0; j < n_contenders; ++j)
        if (cost[contenders[j]] - cost_min < contention) contenders[n++] = contenders[j];
      for (size_t r = 0; r < n_recorded; ++r)
        if (cost[recorded[r]] - cost_min < contention) contenders[n++] = recorded[r];
    }
    n_contenders = n;
    n_recorded = 0;
    next_contender = 0;
    scoring_active = false;
    ++blocks_scored;
    independent += scoring.n * scoring.weight;
    // The residual per sample: the joints less the force's 3 (and the known contact's 3).
    const double residual_dim = std::max(1, dof - (known_link > 0 ? 6 : 3));
    if (history.size() < kHistoryBlocks)
      history.push_back(
          {cost_min, scoring.n * scoring.weight * residual_dim, scoring.tr_s * scoring.weight});
  }

  void finishScoring() {
    if (scoring_active) scoreSome(candidates.size());
  }
};

ContactTracker::ContactTracker(const RobotModel& model, const ContactTrackerOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}

ContactTracker::~ContactTracker() = default;

bool ContactTracker::setJointNoise(const JointVector& sigma_nm) {
  Impl& m = *impl_;
  if (sigma_nm.size() != m.dof || !sigma_nm.allFinite() || (sigma_nm.array() < 0.0).any())
    return false;
  m.noise = sigma_nm.cwiseMax(std::max(m.o.min_joint_noise_nm, 1e-3));
  return true;
}

void ContactTracker::start(double rate_hz) { impl_->start(rate_hz); }

bool ContactTracker::update(const JointVector& q, const JointVector& tau) {
  Impl& m = *impl_;
  if (q.size() != m.dof || tau.size() != m.dof || !q.allFinite() || !tau.allFinite()) return false;
  m.block_sums.S.noalias() += tau * tau.transpose();
  m.block_sums.q += q;
  m.block_sums.tau += tau;
  ++m.block_sums.n;
  if (m.scoring_active) m.scoreSome(m.chunk);
  if (m.block_sums.n >= m.block_samples) m.closeBlock();
  return true;
}

void ContactTracker::flush() {
  Impl& m = *impl_;
  m.finishScoring();
  if (m.block_sums.n > 0) {
    m.closeBlock();
    m.finishScoring();
  }
}

ContactEstimate ContactTracker::estimate(const JointVector& q, const JointVector& tau) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  ContactEstimate est;
  if (m.blocks_scored == 0 || q.size() != m.dof || tau.size() != m.dof || !q.allFinite() ||
      !tau.allFinite())
    return est;
  const size_t nc = m.candidates.size();
  double c_min = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < nc; ++i) c_min = std::min(c_min, m.cost[i]);
  // The grid's weights, each link's mass (candidates are about equally spaced: a sum over a
  // link's candidates measures its valley's width) and best point.
  const double inv_2t = 1.0 / (2.0 * m.temperature());
  std::array<double, kMaxDof + 1> link_mass{};
  std::array<double, kMaxDof + 1> link_best_cost;
  std::array<size_t, kMaxDof + 1> link_best{};
  link_best_cost.fill(std::numeric_limits<double>::infinity());
  double total = 0.0;
  for (size_t i = 0; i < nc; ++i) {
    const double x = (m.cost[i] - c_min) * inv_2t;
    const double w = x < 40.0 ? std::exp(-x) : 0.0;
    m.weights[i] = w;
    const auto k = static_cast<size_t>(m.candidates[i].link);
    link_mass[k] += w;
    total += w;
    if (m.cost[i] < link_best_cost[k]) {
      link_best_cost[k] = m.cost[i];
      link_best[k] = i;
    }
  }
  // Each contending link's best grid point refined on its capsule over the segments (the
  // grid's spacing is coarser than the valley of a long contact's χ²).
  size_t count = m.n_segments;
  if (m.segment_sums.n > 0) m.summarize(m.segment_sums, m.segments[count++]);
  std::array<double, kMaxDof + 1> refined_cost;
  refined_cost.fill(std::numeric_limits<double>::infinity());
  std::array<Vec3, kMaxDof + 1> refined_p, refined_n;
  double r_min = std::numeric_limits<double>::infinity();
  int link = 1;
  for (int k = 1; k <= m.dof; ++k) {
    const auto kk = static_cast<size_t>(k);
    if (!((link_best_cost[kk] - c_min) * inv_2t < 40.0)) continue;
    m.refineLink(k, c_min, inv_2t, count, refined_cost[kk], refined_p[kk], refined_n[kk]);
    if (refined_cost[kk] < r_min) {
      r_min = refined_cost[kk];
      link = k;
    }
  }
  // A link's evidence: its valley's depth (the refined χ²) times its width (how many grid points
  // fit about as well as its best one, Σ exp(−(χ²_c − χ²_best,k) / 2T)): a proximal link where
  // every point explains the torques outweighs a distal one whose few points explain them as
  // well (Occam's factor of the marginal likelihood).
  double p_total = 0.0;
  for (int k = 1; k <= m.dof; ++k) {
    const auto kk = static_cast<size_t>(k);
    const double x = (refined_cost[kk] - r_min) * inv_2t;
    const double width = link_mass[kk] * std::exp((link_best_cost[kk] - c_min) * inv_2t);
    est.link_probability[kk - 1] = x < 40.0 ? width * std::exp(-x) : 0.0;
    p_total += est.link_probability[kk - 1];
  }
  for (int k = 1; k <= m.dof; ++k)
    if (est.link_probability[static_cast<size_t>(k - 1)] >
        est.link_probability[static_cast<size_t>(link - 1)])
      link = k;
  // Occam's rule: the most proximal link within occam_nats of the most probable one (a distal
  // link explains a little of the estimate's error on one more joint).
  const double p_best = est.link_probability[static_cast<size_t>(link - 1)];
  for (int k = 1; k < link; ++k)
    if (est.link_probability[static_cast<size_t>(k - 1)] >= p_best * std::exp(-m.o.occam_nats)) {
      link = k;
      break;
    }
  for (int k = 0; k < m.dof; ++k) est.link_probability[static_cast<size_t>(k)] /= p_total;
  const Vec3 p_L = refined_p[static_cast<size_t>(link)];
  const Vec3 n_L = refined_n[static_cast<size_t>(link)];

  m.dyn.updateKinematics(q);
  const Vec3 x = m.dyn.linkPosition(link);
  const Mat3 R = m.dyn.linkRotation(link);
  est.valid = true;
  est.link = link;
  est.link_set_mass = m.o.link_set_mass;
  est.point_link = p_L;
  est.point = x + R * p_L;
  est.s = m.skel.sOfPoint(m.dyn, link, est.point);
  est.point_sd_m = m.spread(est, link, p_L, refined_p);
  est.ambiguous = est.point_sd_m > m.o.ambiguous_sd_m;
  est.residual = m.fitForce(link, est.point, -(R * n_L), tau, est.force);
  est.objective = r_min;
  // The other links' best points, most probable first.
  std::array<int, kMaxDof> order{};
  size_t no = 0;
  for (int k = 1; k <= m.dof; ++k)
    if (k != link && est.link_probability[static_cast<size_t>(k - 1)] > 1e-6) order[no++] = k;
  std::sort(order.begin(), order.begin() + static_cast<long>(no), [&](int a, int b) {
    return refined_cost[static_cast<size_t>(a)] < refined_cost[static_cast<size_t>(b)];
  });
  for (size_t i = 0; i < no && i < CandidateList::kCapacity; ++i) {
    const int k = order[i];
    const Mat3 Rk = m.dyn.linkRotation(k);
    const Vec3 p = m.dyn.linkPosition(k) + Rk * refined_p[static_cast<size_t>(k)];
    Vec3 F;
    const double residual = m.fitForce(k, p, -(Rk * refined_n[static_cast<size_t>(k)]), tau, F);
    est.alternatives.push_back({k, p, residual});
  }
  est.us = microsSince(t0);
  return est;
}

bool ContactTracker::setKnownContact(int link, const Eigen::Vector3d& point_link) {
  Impl& m = *impl_;
  if (link < 0 || link > m.dof || !point_link.allFinite()) return false;
  // The samples so far are summarised with the contact known until now.
  if (m.block_sums.n > 0) {
    m.closeBlock();
    m.finishScoring();
  }
  if (m.segment_blocks > 0 && m.n_segments < Impl::kMaxSegments) m.closeSegment();
  m.known_link = link;
  m.known_p_L = point_link;
  return true;
}

size_t ContactTracker::historySize() const { return impl_->history.size(); }

ContactTracker::BlockRecord ContactTracker::history(size_t i) const {
  return i < impl_->history.size() ? impl_->history[i] : BlockRecord{};
}

int ContactTracker::blocks() const { return impl_->blocks_scored; }

size_t ContactTracker::candidateCount() const { return impl_->candidates.size(); }

}  // namespace proprio
