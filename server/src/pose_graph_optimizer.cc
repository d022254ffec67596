#include "atlas/server/pose_graph_optimizer.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

#include "atlas/server/edge_information.h"
#include "atlas/server/edge_quality.h"
#include "atlas/server/pose_graph_problem.h"

namespace atlas::server {
namespace {

constexpr double kDegreesToRadians = M_PI / 180.0;
// Exceedances closer than this share are ties, and the weaker edge goes first.
constexpr double kExceedanceTie = 0.05;

// One usable edge between two members, ready for the solver.
struct ComponentEdge {
  PoseGraphEdge problem;
  const storage::EdgeRecord* record = nullptr;
  EdgeQuality quality;
  bool protected_from_suspicion = false;  // pinned or manual: an admin's word
  double translation_bound_m = 0.0;
  bool active = true;
};

struct ComponentProblem {
  std::vector<std::string> members;  // node index -> submap id
  std::vector<alignment::Transform> poses;
  size_t anchor = 0;
  std::vector<ComponentEdge> edges;
};

Eigen::Vector3d BoxCentre(const storage::SubmapRecord& submap) {
  return 0.5 * (submap.bounding_box.min + submap.bounding_box.max);
}

Eigen::Matrix<double, 6, 6> SqrtInformation(const storage::EdgeRecord& edge, double resolution,
                                            const PoseGraphParams& params) {
  const double translation_floor =
      std::max(params.min_translation_sigma_m, params.min_translation_sigma_voxels * resolution);
  const storage::Information6d information = ConditionedInformation(
      edge, params.min_rotation_sigma_deg * kDegreesToRadians, translation_floor);
  return information.llt().matrixU();
}

ComponentProblem BuildProblem(const GraphModel& model, const GraphModel::ComponentInfo& component,
                              const PoseGraphParams& params) {
  ComponentProblem problem;
  std::map<std::string, size_t> index;
  for (const std::string& id : component.submap_ids) {
    index[id] = problem.members.size();
    problem.members.push_back(id);
    problem.poses.push_back(model.FindNode(id)->T_component_submap);
  }
  problem.anchor = index.at(component.anchor_submap_id);
  for (const storage::EdgeRecord& edge : model.edges) {
    if (!storage::IsUsable(edge.status)) continue;
    const auto from = index.find(edge.from_submap_id);
    const auto to = index.find(edge.to_submap_id);
    if (from == index.end() || to == index.end() || from->second == to->second) continue;
    const storage::SubmapRecord& from_map = model.FindNode(edge.from_submap_id)->submap;
    const storage::SubmapRecord& to_map = model.FindNode(edge.to_submap_id)->submap;
    const double coarser = std::max(from_map.resolution, to_map.resolution);
    ComponentEdge entry;
    entry.problem = {from->second, to->second, edge.T_from_to,
                     SqrtInformation(edge, coarser, params), BoxCentre(to_map)};
    entry.record = &edge;
    entry.quality = QualityOf(edge);
    entry.protected_from_suspicion = edge.pinned || edge.method == kManualMethod;
    entry.translation_bound_m =
        std::max(params.suspect_translation_m, params.suspect_translation_voxels * coarser);
    problem.edges.push_back(std::move(entry));
  }
  return problem;
}

std::vector<const PoseGraphEdge*> ActiveEdges(const ComponentProblem& problem) {
  std::vector<const PoseGraphEdge*> active;
  for (const ComponentEdge& edge : problem.edges) {
    if (edge.active) active.push_back(&edge.problem);
  }
  return active;
}

double WhitenedRms(const ComponentProblem& problem) {
  double sum = 0.0;
  int count = 0;
  for (const ComponentEdge& edge : problem.edges) {
    if (!edge.active) continue;
    const EdgeResidual r =
        ResidualOf(edge.problem, problem.poses[edge.problem.from], problem.poses[edge.problem.to]);
    sum += r.whitened.squaredNorm();
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / count);
}

// How far beyond the suspect bounds the edge disagrees (> 1 = beyond).
double Exceedance(const ComponentEdge& edge, const EdgeResidual& residual,
                  const PoseGraphParams& params) {
  return std::max(residual.rotation_deg / params.suspect_rotation_deg,
                  residual.translation_m / edge.translation_bound_m);
}

// True when the active edges without `skip` still join every member.
bool StaysConnected(const ComponentProblem& problem, size_t skip) {
  std::vector<size_t> parent(problem.members.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  size_t sets = problem.members.size();
  for (size_t i = 0; i < problem.edges.size(); ++i) {
    if (i == skip || !problem.edges[i].active) continue;
    const size_t a = find(problem.edges[i].problem.from), b = find(problem.edges[i].problem.to);
    if (a != b) {
      parent[a] = b;
      --sets;
    }
  }
  return sets == 1;
}

// The edge to leave out next: the one furthest beyond the bounds whose removal keeps the
// component whole (ties: the weaker edge); -1 when every active edge agrees.
int WorstDisagreement(const ComponentProblem& problem, const PoseGraphParams& params) {
  struct Candidate {
    size_t index;
    double exceedance;
  };
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < problem.edges.size(); ++i) {
    const ComponentEdge& edge = problem.edges[i];
    if (!edge.active || edge.protected_from_suspicion) continue;
    const EdgeResidual r =
        ResidualOf(edge.problem, problem.poses[edge.problem.from], problem.poses[edge.problem.to]);
    const double exceedance = Exceedance(edge, r, params);
    if (exceedance > 1.0) candidates.push_back({i, exceedance});
  }
  std::sort(candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
    if (std::abs(a.exceedance - b.exceedance) >
        kExceedanceTie * std::max(a.exceedance, b.exceedance)) {
      return a.exceedance > b.exceedance;
    }
    return problem.edges[a.index].quality < problem.edges[b.index].quality;
  });
  for (const Candidate& candidate : candidates) {
    if (StaysConnected(problem, candidate.index)) return static_cast<int>(candidate.index);
  }
  return -1;
}

ComponentPoses Collect(const ComponentProblem& problem, const GraphModel& model,
                       const GraphModel::ComponentInfo& component) {
  ComponentPoses out;
  for (size_t i = 0; i < problem.members.size(); ++i) {
    out.poses.push_back({problem.members[i], model.FindNode(problem.members[i])->submap.version,
                         component.component_id, problem.poses[i].matrix(),
                         component.inputs_fingerprint});
  }
  for (const ComponentEdge& edge : problem.edges) {
    if (edge.active) {
      ++out.edges_used;
      continue;
    }
    const EdgeResidual r =
        ResidualOf(edge.problem, problem.poses[edge.problem.from], problem.poses[edge.problem.to]);
    out.suspects.push_back({edge.record->edge_id, r.rotation_deg, r.translation_m});
  }
  return out;
}

SolveReport Solve(ComponentProblem& problem, const PoseGraphParams& params, double robust_scale,
                  const std::function<bool()>& stop) {
  return SolvePoseGraph(problem.poses, problem.anchor, ActiveEdges(problem), params.max_iterations,
                        robust_scale, stop);
}

absl::Status Cancelled() { return absl::CancelledError("pose-graph optimisation cancelled"); }

}  // namespace

absl::StatusOr<ComponentPoses> OptimiseComponent(const GraphModel& model,
                                                 const GraphModel::ComponentInfo& component,
                                                 const PoseGraphParams& params,
                                                 const std::function<bool()>& stop) {
  const auto started = std::chrono::steady_clock::now();
  ComponentProblem problem = BuildProblem(model, component, params);
  const double initial_rms = WhitenedRms(problem);
  int solves = 0;
  // Least squares first: from spanning-tree poses that trusted a wrong edge, the robust loss
  // alone could settle where that edge fits and the edges that disagree look like the outliers.
  // Spread over the cycles first, the wrong edge stands out.
  for (double scale : {0.0, params.robust_scale}) {
    if (problem.edges.empty()) break;
    ++solves;
    if (Solve(problem, params, scale, stop).cancelled) return Cancelled();
  }
  for (int found = 0; found < params.max_suspects && !problem.edges.empty(); ++found) {
    const int worst = WorstDisagreement(problem, params);
    if (worst < 0) break;
    problem.edges[worst].active = false;
    ++solves;
    if (Solve(problem, params, params.robust_scale, stop).cancelled) return Cancelled();
  }
  ComponentPoses out = Collect(problem, model, component);
  out.solves = solves;
  out.initial_rms = initial_rms;
  out.final_rms = WhitenedRms(problem);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace atlas::server
