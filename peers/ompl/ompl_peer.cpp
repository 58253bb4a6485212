// OMPL's planners on covplan's joint-space problems, at fixed time budgets, written as covplan's
// sweep records (README.md says how to build and run it).
//
// The problem is covplan's, through covplan_peer.h: the scenario file, the start configuration,
// the joint limits, the collision rules, the Σ-length metric and the goal pose's self-motion set
// (sampled by closed-form inverse kinematics). OMPL supplies the planners and its path
// simplifier; each path is checked again by covplan's rules before it is recorded.

#include <ompl/base/Planner.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/RejectionInfSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "covplan_peer.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The share of a budget left to OMPL's path simplifier after the planner stops.
constexpr double kSimplifyShare = 0.1;
// How often the first-solution watcher asks the planner for its best cost, seconds.
constexpr double kWatchPeriod = 0.0005;
// Goal samples tried before sampleGoal gives up on a free one.
constexpr int kGoalAttempts = 1000;
// Goal configurations a planner may draw in a run: BIT* draws them all before it starts, PRM* one
// a millisecond (LazyPRM* one a solve), so the self-motion set of 4 links and more is drawn
// from, not exhausted.
constexpr unsigned int kGoalSamples = 100;

const double *values(const ob::State *state) {
    return state->as<ob::RealVectorStateSpace::StateType>()->values;
}

double *values(ob::State *state) {
    return state->as<ob::RealVectorStateSpace::StateType>()->values;
}

// Into (−π, π], as covplan's wrap_angle: −π itself is +π, so both turn the same way round.
double wrap(double angle) {
    const double wrapped = std::remainder(angle, 2.0 * M_PI);
    return wrapped <= -M_PI ? wrapped + 2.0 * M_PI : wrapped;
}

// The torus of joint angles (joints without limits wrap), with covplan's Σ-length as distance.
class JointSpace : public ob::RealVectorStateSpace {
public:
    explicit JointSpace(const CovplanPeer *peer)
        : ob::RealVectorStateSpace(covplan_peer_joints(peer)), peer_(peer) {
        const size_t n = covplan_peer_joints(peer);
        ob::RealVectorBounds bounds(n);
        for (size_t j = 0; j < n; ++j) {
            double lower = 0.0, upper = 0.0;
            wraps_.push_back(covplan_peer_joint_range(peer, j, &lower, &upper) != 0);
            bounds.setLow(j, lower);
            bounds.setHigh(j, upper);
        }
        setBounds(bounds);
        sigma_.resize(n * n);
        covplan_peer_sigma(peer, sigma_.data());
        setName("covplan joints");
    }

    double distance(const ob::State *a, const ob::State *b) const override {
        return covplan_peer_distance(peer_, values(a), values(b));
    }

    // The straight joint motion covplan checks: wrapping joints the shorter way round.
    void interpolate(const ob::State *from, const ob::State *to, double t,
                     ob::State *state) const override {
        for (size_t j = 0; j < wraps_.size(); ++j) {
            double step = values(to)[j] - values(from)[j];
            if (wraps_[j]) step = wrap(step);
            double angle = values(from)[j] + t * step;
            values(state)[j] = wraps_[j] ? wrap(angle) : angle;
        }
    }

    void enforceBounds(ob::State *state) const override {
        for (size_t j = 0; j < wraps_.size(); ++j)
            if (wraps_[j]) values(state)[j] = wrap(values(state)[j]);
        ob::RealVectorStateSpace::enforceBounds(state);
    }

    // The longest distance: half a turn for a wrapping joint, the whole range for a limited one.
    double getMaximumExtent() const override {
        const size_t n = wraps_.size();
        double squared = 0.0;
        for (size_t i = 0; i < n; ++i)
            for (size_t k = 0; k < n; ++k)
                squared += std::fabs(sigma_[i * n + k]) * span(i) * span(k);
        return std::sqrt(squared);
    }

    // The volume in the Σ-metric: the box's, times sqrt(det Σ).
    double getMeasure() const override {
        return ob::RealVectorStateSpace::getMeasure() * std::sqrt(determinant());
    }

private:
    double span(size_t joint) const {
        const auto &bounds = getBounds();
        return wraps_[joint] ? M_PI : bounds.high[joint] - bounds.low[joint];
    }

    double determinant() const {
        const size_t n = wraps_.size();
        std::vector<double> a = sigma_;
        double det = 1.0;
        for (size_t c = 0; c < n; ++c) {  // Σ is positive definite: no pivoting needed.
            det *= a[c * n + c];
            for (size_t r = c + 1; r < n; ++r) {
                const double factor = a[r * n + c] / a[c * n + c];
                for (size_t k = c; k < n; ++k) a[r * n + k] -= factor * a[c * n + k];
            }
        }
        return det;
    }

    const CovplanPeer *peer_;
    std::vector<bool> wraps_;
    std::vector<double> sigma_;
};

class Validity : public ob::StateValidityChecker {
public:
    Validity(const ob::SpaceInformationPtr &si, const CovplanPeer *peer)
        : ob::StateValidityChecker(si), peer_(peer) {}
    bool isValid(const ob::State *state) const override {
        return covplan_peer_state_free(peer_, values(state)) != 0;
    }

private:
    const CovplanPeer *peer_;
};

// Motions are checked by covplan's motion_collision, as densely as covplan checks its own.
class Motions : public ob::MotionValidator {
public:
    Motions(const ob::SpaceInformationPtr &si, const CovplanPeer *peer)
        : ob::MotionValidator(si), peer_(peer) {}
    bool checkMotion(const ob::State *from, const ob::State *to) const override {
        const bool free = covplan_peer_motion_free(peer_, values(from), values(to)) != 0;
        (free ? valid_ : invalid_)++;
        return free;
    }
    // covplan reports no last free configuration: the start of the motion stands for it.
    bool checkMotion(const ob::State *from, const ob::State *to,
                     std::pair<ob::State *, double> &last_valid) const override {
        if (checkMotion(from, to)) return true;
        if (last_valid.first != nullptr) si_->copyState(last_valid.first, from);
        last_valid.second = 0.0;
        return false;
    }

private:
    const CovplanPeer *peer_;
};

// The goal pose's self-motion set: the first N − 3 joints drawn at random, the last three in
// closed form. A configuration is in it when covplan says it is at the goal pose. Its distance
// is covplan's certified lower bound on the Σ-length still to go, so informed planners'
// cost-to-go stays admissible.
class SelfMotionSet : public ob::GoalSampleableRegion {
public:
    SelfMotionSet(const ob::SpaceInformationPtr &si, const CovplanPeer *peer)
        : ob::GoalSampleableRegion(si), peer_(peer), joints_(covplan_peer_joints(peer)),
          fallback_(joints_) {
        setThreshold(0.0);
        for (size_t j = 0; j + 3 < joints_; ++j) {
            double lower = 0.0, upper = 0.0;
            covplan_peer_joint_range(peer, j, &lower, &upper);
            ranges_.emplace_back(lower, upper);
        }
        // What a failed draw returns: a free goal configuration if one is found now, the start
        // (free, not a goal) if none is.
        covplan_peer_start(peer, fallback_.data());
        std::vector<double> found(joints_);
        if (draw(found.data())) fallback_ = found;
    }

    bool isSatisfied(const ob::State *state) const override {
        return covplan_peer_at_goal(peer_, values(state)) != 0;
    }

    bool isSatisfied(const ob::State *state, double *distance) const override {
        if (distance != nullptr) *distance = distanceGoal(state);
        return isSatisfied(state);
    }

    double distanceGoal(const ob::State *state) const override {
        return covplan_peer_goal_bound(peer_, values(state));
    }

    void sampleGoal(ob::State *state) const override {
        if (!draw(values(state))) std::copy(fallback_.begin(), fallback_.end(), values(state));
    }

    unsigned int maxSampleCount() const override { return joints_ == 3 ? 2 : kGoalSamples; }

private:
    // A free configuration at the goal pose into `q`; false if none was found.
    bool draw(double *q) const {
        std::vector<double> free(ranges_.size()), found(2 * joints_);
        for (int attempt = 0; attempt < kGoalAttempts; ++attempt) {
            for (size_t j = 0; j < ranges_.size(); ++j)
                free[j] = rng_.uniformReal(ranges_[j].first, ranges_[j].second);
            const size_t count =
                covplan_peer_goal_configurations(peer_, free.data(), found.data());
            // Three links have at most two goal configurations: taken in turn, so that a
            // planner allowed two samples gets both.
            const size_t first = joints_ == 3 ? drawn_++ % 2 : rng_.uniformInt(0, 1);
            for (size_t k = 0; k < count; ++k) {
                const double *candidate = &found[((first + k) % count) * joints_];
                if (covplan_peer_state_free(peer_, candidate) != 0) {
                    std::copy(candidate, candidate + joints_, q);
                    return true;
                }
            }
        }
        return false;
    }

    const CovplanPeer *peer_;
    size_t joints_;
    std::vector<double> fallback_;
    std::vector<std::pair<double, double>> ranges_;
    mutable ompl::RNG rng_;
    mutable size_t drawn_ = 0;
};

// Path length in the Σ-metric; informed sampling by rejection, since OMPL's direct sampler
// assumes a Euclidean space and a single goal state.
class SigmaLength : public ob::PathLengthOptimizationObjective {
public:
    using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
    ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr &problem,
                                                     unsigned int max_calls) const override {
        return std::make_shared<ob::RejectionInfSampler>(problem, max_calls);
    }
};

const char *const kPlanners = "RRTstar,InformedRRTstar,PRMstar,LazyPRMstar,BITstar";

bool is_planner(const std::string &name) {
    for (const auto &known : {"RRTstar", "InformedRRTstar", "PRMstar", "LazyPRMstar", "BITstar"})
        if (name == known) return true;
    return false;
}

ob::PlannerPtr make_planner(const std::string &name, const ob::SpaceInformationPtr &si) {
    if (name == "RRTstar") return std::make_shared<og::RRTstar>(si);
    if (name == "InformedRRTstar") return std::make_shared<og::InformedRRTstar>(si);
    if (name == "PRMstar") return std::make_shared<og::PRMstar>(si);
    if (name == "LazyPRMstar") return std::make_shared<og::LazyPRMstar>(si);
    // BIT*'s default is its k-nearest version, which OMPL names kBITstar.
    if (name == "BITstar") return std::make_shared<og::BITstar>(si, "kBITstar");
    return nullptr;
}

// The planner's best cost so far, from its progress properties (+inf before a first path).
std::function<double()> best_cost_of(const ob::PlannerPtr &planner) {
    for (const auto &[name, property] : planner->getPlannerProgressProperties())
        if (name.rfind("best cost", 0) == 0)
            return [property = property] {
                const double cost = std::strtod(property().c_str(), nullptr);
                return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
            };
    return [] { return std::numeric_limits<double>::infinity(); };
}

struct Run {
    bool solved = false;
    double cost = kNaN;      // the planner's path
    double executed = kNaN;  // after simplification
    size_t edges = 0;
    double total = 0.0;
    double first = kNaN;
    size_t vertices = 0;
    std::string error;
};

using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// The states of the planner's tree or roadmap. BIT*'s planner data holds every sample, and
// keeps them alive across runs, so its own count is read instead.
size_t vertices_of(const ob::PlannerPtr &planner, const ob::SpaceInformationPtr &si) {
    const auto properties = planner->getPlannerProgressProperties();
    const auto found = properties.find("current graph vertices INTEGER");
    if (found != properties.end()) return std::strtoull(found->second().c_str(), nullptr, 10);
    ob::PlannerData data(si);
    planner->getPlannerData(data);
    return data.numVertices();
}

// The Σ-length of `path` by covplan's rules, or NaN with the reason in `why`.
double checked_length(const CovplanPeer *peer, const og::PathGeometric &path, std::string &why) {
    std::vector<double> states;
    for (size_t k = 0; k < path.getStateCount(); ++k) {
        const ob::State *state = path.getState(k);
        states.insert(states.end(), values(state), values(state) + covplan_peer_joints(peer));
    }
    char reason[512] = {0};
    const double length =
        covplan_peer_path_length(peer, states.data(), path.getStateCount(), reason, sizeof reason);
    why = reason;
    return length;
}

Run plan_once(const CovplanPeer *peer, const std::string &name, double budget) {
    const auto started = Clock::now();
    auto space = std::make_shared<JointSpace>(peer);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<Validity>(si, peer));
    si->setMotionValidator(std::make_shared<Motions>(si, peer));
    si->setup();
    auto problem = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> start(space);
    covplan_peer_start(peer, values(start.get()));
    problem->addStartState(start);
    auto goal = std::make_shared<SelfMotionSet>(si, peer);
    problem->setGoal(goal);
    problem->setOptimizationObjective(std::make_shared<SigmaLength>(si));
    ob::PlannerPtr planner = make_planner(name, si);
    planner->setProblemDefinition(problem);
    // Timed from here: BIT* draws its goal configurations in setup().
    planner->setup();

    Run run;
    const auto best_cost = best_cost_of(planner);
    std::atomic<double> first{kNaN};
    const ob::PlannerTerminationCondition watcher(
        [&] {
            if (std::isnan(first.load()) && std::isfinite(best_cost())) first = since(started);
            return false;
        },
        kWatchPeriod);
    const double planning = budget * (1.0 - kSimplifyShare);
    const ob::PlannerStatus status = planner->solve(ob::plannerOrTerminationCondition(
        ob::timedPlannerTerminationCondition(std::max(0.0, planning - since(started))), watcher));
    watcher.terminate();
    if (problem->hasExactSolution()) {
        if (std::isnan(first.load())) first = since(started);  // found in the last period
        og::PathGeometric path = *problem->getSolutionPath()->as<og::PathGeometric>();
        std::string why;
        run.cost = checked_length(peer, path, why);
        if (std::isfinite(run.cost)) {
            const double left = budget - since(started);
            if (left > 0.0) {
                og::PathSimplifier simplifier(si, goal);
                simplifier.simplify(path, ob::timedPlannerTerminationCondition(left), false);
            }
            run.executed = checked_length(peer, path, why);
        }
        run.total = since(started);
        run.solved = std::isfinite(run.executed);
        run.edges = path.getStateCount() - 1;
        if (!run.solved) run.error = "covplan rejects OMPL's path: " + why;
    } else {
        run.total = since(started);
        if (status != ob::PlannerStatus::TIMEOUT &&
            status != ob::PlannerStatus::APPROXIMATE_SOLUTION)
            run.error = std::string("OMPL: ") + status.asString();
    }
    run.first = run.solved ? first.load() : kNaN;
    run.vertices = vertices_of(planner, si);
    return run;
}

std::vector<std::string> split(const std::string &text) {
    std::vector<std::string> parts;
    std::stringstream stream(text);
    for (std::string part; std::getline(stream, part, ',');)
        if (!part.empty()) parts.push_back(part);
    return parts;
}

const char *const kUsage =
    "usage: ompl_peer [--planners LIST] [--budgets SECONDS,...] [--runs N] [--seed S]\n"
    "                 [--first-job J] --out DIR SCENARIO.toml...\n"
    "Plans each scenario file's joint-space problem with OMPL's planners (default: %s) for\n"
    "each budget (default 0.1,1 s), N runs each (default 10), and appends covplan sweep records\n"
    "to DIR/records.jsonl, numbered from J (default 0); `sweep --merge` reads them.\n";

int usage(const std::string &problem) {
    std::fprintf(stderr, "ompl_peer: %s\n", problem.c_str());
    std::fprintf(stderr, kUsage, kPlanners);
    return 2;
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> planners = split(kPlanners), scenarios;
    std::vector<double> budgets = {0.1, 1.0};
    long runs = 10, seed = 1, first_job = 0;
    std::string out;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
        auto number = [&](long &into, long least) {
            const std::string text = next();
            char *end = nullptr;
            into = std::strtol(text.c_str(), &end, 10);
            return !text.empty() && *end == '\0' && into >= least;
        };
        if (arg == "--help" || arg == "-h") {
            std::printf(kUsage, kPlanners);
            return 0;
        } else if (arg == "--planners") {
            planners = split(next());
        } else if (arg == "--budgets") {
            budgets.clear();
            for (const auto &text : split(next())) {
                char *end = nullptr;
                const double seconds = std::strtod(text.c_str(), &end);
                if (*end != '\0' || !(seconds > 0.0) || !std::isfinite(seconds))
                    return usage("--budgets " + text + ": seconds, finite and > 0");
                budgets.push_back(seconds);
            }
        } else if (arg == "--runs") {
            if (!number(runs, 1)) return usage("--runs: a whole number >= 1");
        } else if (arg == "--seed") {
            if (!number(seed, 0)) return usage("--seed: a whole number >= 0");
        } else if (arg == "--first-job") {
            if (!number(first_job, 0)) return usage("--first-job: a whole number >= 0");
        } else if (arg == "--out") {
            out = next();
        } else if (arg.rfind("--", 0) == 0) {
            return usage("unknown option " + arg);
        } else {
            scenarios.push_back(arg);
        }
    }
    if (out.empty()) return usage("--out DIR is required");
    if (scenarios.empty()) return usage("give at least one scenario file");
    if (budgets.empty()) return usage("--budgets: at least one");
    for (const auto &name : planners)
        if (!is_planner(name))
            return usage("unknown planner " + name + " (known: " + kPlanners + ")");
    if (std::system(("mkdir -p '" + out + "'").c_str()) != 0)
        return usage("cannot create " + out);
    const std::string records = out + "/records.jsonl";
    std::ofstream(records, std::ios::trunc);

    ompl::msg::setLogLevel(std::getenv("OMPL_PEER_DEBUG") ? ompl::msg::LOG_DEBUG : ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed));
    const std::string version = "ompl " + std::to_string(OMPL_MAJOR_VERSION) + "." +
                                std::to_string(OMPL_MINOR_VERSION) + "." +
                                std::to_string(OMPL_PATCH_VERSION);
    long job = first_job;
    int failures = 0;
    for (const auto &file : scenarios) {
        char why[1024] = {0};
        CovplanPeer *peer = covplan_peer_open(file.c_str(), why, sizeof why);
        if (peer == nullptr) {
            std::fprintf(stderr, "ompl_peer: %s: %s\n", file.c_str(), why);
            ++failures;
            continue;
        }
        for (const auto &name : planners) {
            for (const double budget : budgets) {
                std::ostringstream label;
                label << "ompl:" << name << "@" << budget << "s";
                const std::string planner = label.str();
                for (long r = 0; r < runs; ++r) {
                    covplan_peer_reset_counters(peer);
                    const Run run = plan_once(peer, name, budget);
                    const CovplanPeerRecord record = {
                        static_cast<uint64_t>(job++), planner.c_str(), static_cast<uint64_t>(seed),
                        static_cast<uint32_t>(r), run.solved ? 1 : 0, run.cost, run.executed, run.edges,
                        run.total, run.first, run.vertices,
                        run.error.empty() ? nullptr : run.error.c_str(), version.c_str()};
                    if (covplan_peer_write_record(peer, records.c_str(), &record, why,
                                                  sizeof why) != 0) {
                        std::fprintf(stderr, "ompl_peer: %s\n", why);
                        covplan_peer_close(peer);
                        return 1;
                    }
                    if (!run.error.empty()) ++failures;
                    const std::string found =
                        run.solved ? "Σ-length " + std::to_string(run.executed) : "no path";
                    std::fprintf(stderr, "%s %s run %ld: %s in %.3f s%s%s\n",
                                 covplan_peer_problem(peer), planner.c_str(), r, found.c_str(),
                                 run.total, run.error.empty() ? "" : ": ", run.error.c_str());
                }
            }
        }
        covplan_peer_close(peer);
    }
    std::fprintf(stderr, "wrote %ld records to %s\n", job - first_job, records.c_str());
    return failures == 0 ? 0 : 1;
}
