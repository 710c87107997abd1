// Experiment planning: which configurations the robot should visit, chosen
// from the nominal rig before any data (planning happens before calibration).
//
// Candidates are drawn uniformly within the rig's reading limits, at a few
// head poses (the head holds still while the arm visits several, as the
// tracker's background model needs), and kept when the nominal rig sees the
// tip in front of both cameras, inside both images by a margin, of a size the
// tracker takes for a tip, not hidden by a link nor crossed by the pointer
// that carries it (model/body.h), and outside every exclusion. Each candidate's
// image-space Jacobian over the free parameters (the rows of the paper's C,
// eq. 17), with its columns scaled to unit RMS over the candidates, is its
// information J_iᵀJ_i. A design's information is the sum over its
// configurations, M = Σ J_iᵀJ_i, and a criterion scores it:
//
//   d     D-optimality: log det M (the volume of the confidence ellipsoid);
//   a_intrinsics  A-optimality of the cameras' intrinsics: trace of their
//         block of M⁻¹ (column-scaled units);
//   a_tip A-optimality of the predicted tip position: the mean over workspace
//         configurations of trace(J_P M⁻¹ J_Pᵀ), J_P the tip's derivative in
//         base coordinates;
//   nai   Nahvi & Hollerbach's noise amplification index σ_min²/σ_max of the
//         stacked Jacobian (for comparison; evaluated on a candidate subset).
//
// The search is greedy (each step adds the candidate that improves the
// criterion most, by rank-k updates of M⁻¹ kept for every candidate) followed
// by exchange passes (each selected configuration in turn removed and the best
// candidate added back: Fedorov's exchange in its sequential form), with image
// coverage as a constraint: no image cell (a coverage grid per camera) takes
// more than its share of the configurations while others are reachable.
// Finally the configurations are ordered for a real robot: grouped by head
// pose (each group at least min_run long), and within and between groups by
// nearest neighbour and 2-opt on joint travel.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "model/body.h"
#include "model/rig.h"
#include "plan/options.h"

namespace autocal::plan {


struct Summary {
  bool ok = false;
  std::string message;            // one sentence
  int drawn = 0;                  // configurations drawn within the limits
  int visible = 0;                // of which candidates (seen, not hidden, not excluded)
  double criterion_value = 0;     // the chosen design's score (d: log det of the scaled M)
  double log_det = 0;             // log det of the scaled M, whatever the criterion
  int cells_left = 0, cells_right = 0;  // coverage cells holding a tip, per camera
  double travel = 0;              // rad: Σ over moves and joints of |Δreading|, in the planned order
  double random_travel = 0;       // rad: the same configurations in random order (mean of 20 shuffles)
  // The predicted 1σ tip uncertainty in base coordinates at the nominal rig,
  // per unit of image noise (length units per image unit): the median over
  // the candidates of sqrt(trace(J_P M⁻¹ J_Pᵀ)). Of the plan, and of as many
  // candidates drawn at random (the design the plan is measured against).
  // NaN when the design does not determine every free parameter.
  double tip_sigma = NAN, random_tip_sigma = NAN;
  double seconds = 0;             // wall time of the planning
};

// The cell of the coverage grid (grid_x × grid_y over the image) that an
// image point falls in, row by row from the top left; −1 outside the image or
// for a camera without a size. The planner balances these cells and the
// report counts them, so both count the same cells.
int CoverageCell(const model::CameraLayout& camera, double u, double v, int grid_x, int grid_y);

struct Plan {
  std::vector<Eigen::VectorXd> configurations;  // readings, in visiting order
  // What each shows (model::Sample::point): the tip of the arm it is for
  // (rig.arms; 0 with one arm).
  std::vector<int> points;
  std::vector<int> head_pose;                   // the head pose group of each, from 0
  Summary summary;
};

// The candidate set and the search; holds each candidate's scaled Jacobian.
class Planner {
 public:
  // Draws and evaluates the candidates at the nominal rig. Check ok() after.
  Planner(const model::Rig& nominal, const Options& options);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  bool ok() const;
  const std::string& message() const;
  int NumCandidates() const;
  const Eigen::VectorXd& Candidate(int i) const;

  // The incremental form, for the live loop: configurations already visited
  // (their information enters M), then the index of the best candidate to
  // visit next, or −1 when none improves the criterion.
  void AddVisited(const Eigen::VectorXd& readings, int target = 0);
  void AddCandidate(int index);
  int NextBest() const;
  // The best candidate at one head pose (a run of configurations while the
  // head holds still), −1 when none is left there.
  int NextBest(int head_pose) const;
  int HeadPoseOf(int index) const;
  // A candidate that turned out unreachable: never chosen, adds nothing.
  void Exclude(int index);

  // The whole design: greedy to options.count, exchange passes, head-pose runs
  // and ordering. Equals repeated NextBest/AddCandidate up to the exchange.
  Plan Batch();

  // `count` candidates drawn at random (same candidates, limits and
  // visibility: the baseline a plan is measured against), in draw order, with
  // the same summary figures. Leaves the planner's state as it found it.
  Plan RandomDesign(int count, std::uint64_t seed);

  // Forgets every configuration added.
  void Reset();

  // A criterion's value for any set of configurations at the nominal rig, in
  // this planner's column scaling (configurations the nominal rig cannot
  // evaluate add nothing). For d and nai larger is better; for the A
  // criteria smaller.
  double Evaluate(const std::vector<Eigen::VectorXd>& configurations, Criterion criterion,
                  const std::vector<int>& points = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: a planner and its batch design, given the configurations
// already visited (and the target each showed: model::Sample::point), whose
// information the design then builds on.
Plan PlanConfigurations(const model::Rig& nominal, const Options& options, const std::vector<Eigen::VectorXd>& visited = {},
                        const std::vector<int>& visited_points = {});

// Σ over consecutive configurations and readings of |Δreading| (rad).
double JointTravel(const std::vector<Eigen::VectorXd>& configurations);

}  // namespace autocal::plan
