// Implements the shared machinery of src/ident/problem_impl.hpp: parameters,
// channels, the solve loop with noise estimation, the covariance
// (ceres::Covariance) and the identifiability verdicts.
#include "problem_impl.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "liedyn/core/error.hpp"
#include "liedyn/ident/actuator_map.hpp"

namespace liedyn::ident {

const char* methodName(Method m) {
  switch (m) {
    case Method::kStatic: return "static";
    case Method::kEquationError: return "equation-error";
    case Method::kOutputError: return "output-error";
  }
  return "unknown";
}

Method methodFromName(const std::string& name) {
  for (Method m : {Method::kStatic, Method::kEquationError, Method::kOutputError})
    if (name == methodName(m)) return m;
  detail::throwInvalid("unknown identification method '", name,
                       "'; the methods are: static, equation-error, output-error");
}

const char* lossName(Loss l) {
  switch (l) {
    case Loss::kNone: return "none";
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
  }
  return "unknown";
}

Loss lossFromName(const std::string& name) {
  for (Loss l : {Loss::kNone, Loss::kHuber, Loss::kCauchy})
    if (name == lossName(l)) return l;
  detail::throwInvalid("unknown loss '", name, "'; the losses are: none, huber, cauchy");
}

std::vector<std::string> parameterNames() {
  return {"k2",     "kappa",  "mass",       "Jxx",       "Jyy",       "Jzz",          "drag_x",
          "drag_y", "drag_z", "accel_bias", "gyro_bias", "motor_tau", "actuator_c<k>"};
}

std::string actuatorCoefficientName(std::size_t k) { return "actuator_c" + std::to_string(k); }

namespace internal {
namespace {

// Huber's k = 1.345 and Cauchy's c = 2.385: 95% asymptotic efficiency at
// the Gaussian (Holland & Welsch 1977, "Robust regression using
// iteratively reweighted least-squares").
constexpr double kHuberDefault = 1.345;
constexpr double kCauchyDefault = 2.385;
// MAD -> sigma for Gaussian data: 1 / Phi^-1(3/4).
constexpr double kMadToSigma = 1.482602218505602;
// Lower bound of a positive constant, in units of its initial value: a
// thousandth of the initial guess (the estimators' initial guesses are
// within a factor of a few of the truth; a constant driven to the bound is
// reported as such).
constexpr double kPositiveLowerBound = 1e-3;
// Residuals beyond this many robust sigmas are clipped when the
// autocorrelation is estimated (gross outliers would dominate it).
constexpr double kAutocorrelationClip = 3.0;
// At most this many least-squares passes of the refit of the inliers
// (Core::refit), each with the noise levels of the one before; they stop
// when no parameter moves by more than Core::pass_tolerance.
constexpr int kMaxRefitPasses = 20;
// Longest lag of the autocorrelation sum.
constexpr std::size_t kMaxLag = 400;
// A null-space direction names the parameters with a component at least this
// large (the direction has unit norm).
constexpr double kNullSpaceComponent = 0.15;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  return v[m];
}

/// sqrt(1 + 2 sum rho_k) over the initial positive sequence (Geyer 1992,
/// "Practical Markov chain Monte Carlo", Stat. Sci. 7: the sum stops at the
/// first lag whose autocorrelation is not positive).
double inflation(const std::vector<std::vector<double>>& series, double clip) {
  double r0 = 0.0;
  for (const auto& s : series)
    for (double r : s) r0 += std::clamp(r, -clip, clip) * std::clamp(r, -clip, clip);
  if (!(r0 > 0)) return 1.0;
  double sum = 0.0;
  for (std::size_t k = 1; k <= kMaxLag; ++k) {
    double rk = 0.0;
    bool any = false;
    for (const auto& s : series) {
      for (std::size_t i = 0; i + k < s.size(); ++i) {
        rk += std::clamp(s[i], -clip, clip) * std::clamp(s[i + k], -clip, clip);
        any = true;
      }
    }
    if (!any) break;
    const double rho = rk / r0;
    if (!(rho > 0)) break;
    sum += rho;
  }
  return std::sqrt(std::max(1.0, 1.0 + 2.0 * sum));
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

Core::Core() = default;

void BlockArena::reserve(std::size_t n) {
  if (data_) throw std::logic_error("identification: the parameter block arena is reserved twice");
  data_ = std::make_unique<double[]>(n);
  capacity_ = n;
}

double* BlockArena::allocate(std::size_t n, double init) {
  if (used_ + n > capacity_)
    throw std::logic_error("identification: the parameter block arena holds " + std::to_string(capacity_) +
                           " doubles, " + std::to_string(used_ + n) + " are asked for (estimator's count wrong)");
  double* p = data_.get() + used_;
  std::fill(p, p + n, init);
  used_ += n;
  return p;
}

void checkFreeNames(const std::vector<std::string>& free, const std::vector<std::string>& accepted,
                    const char* method) {
  for (const std::string& f : free) {
    if (std::find(accepted.begin(), accepted.end(), f) == accepted.end()) {
      std::string list;
      for (const auto& a : accepted) list += (list.empty() ? "" : ", ") + a;
      detail::throwInvalid("the ", method, " cannot estimate '", f, "'; it estimates: ", list);
    }
  }
}

Param* Core::addParam(const std::string& name, const std::string& unit, double initial, double scale,
                      bool positive, const std::string& base_name) {
  if (!std::isfinite(initial) || !(scale > 0) || !std::isfinite(scale))
    detail::throwInvalid("identification: parameter ", name, " has initial value ", initial, " and scale ",
                         scale);
  auto p = std::make_unique<Param>();
  p->name = name;
  p->unit = unit;
  p->initial = initial;
  p->scale = scale;
  p->x = arena.allocate(1, initial / scale);
  p->positive = positive;
  p->free = std::find(options.free.begin(), options.free.end(), base_name) != options.free.end();
  params.push_back(std::move(p));
  return params.back().get();
}

Param* Core::find(const std::string& name) const {
  for (const auto& p : params)
    if (p->name == name) return p.get();
  return nullptr;
}

void Core::finalizeParams() {
  for (const auto& p : params) {
    if (!problem.HasParameterBlock(p->x)) continue;
    if (!p->free) {
      problem.SetParameterBlockConstant(p->x);
    } else if (p->positive) {
      problem.SetParameterLowerBound(p->x, 0, kPositiveLowerBound);
    }
  }
}

Constants Core::addConstants() {
  Constants k;
  const quad::VehicleParams& v = vehicle;
  const double drag_scale = v.mass * 0.1;  // 0.1 m/s^2 per m/s
  k.k2 = addParam("k2", "N/(rad/s)^2", v.k2, v.k2, true, "k2");
  k.kappa = addParam("kappa", "m", v.kappa(), v.kappa(), true, "kappa");
  const char* jn[3] = {"Jxx", "Jyy", "Jzz"};
  const char* dn[3] = {"drag_x", "drag_y", "drag_z"};
  for (int a = 0; a < 3; ++a) {
    k.J[static_cast<std::size_t>(a)] = addParam(jn[a], "kg m^2", v.inertia(a), v.inertia(a), true, jn[a]);
    k.D[static_cast<std::size_t>(a)] = addParam(dn[a], "N s/m", v.linear_drag(a),
                                                std::max(std::abs(v.linear_drag(a)), drag_scale), false, dn[a]);
  }
  k.mass = options.mass_per_log ? nullptr : addParam("mass", "kg", v.mass, v.mass, true, "mass");
  return k;
}

int Core::addChannel(const std::string& name, const std::string& unit, double sigma) {
  Channel c;
  c.name = name;
  c.unit = unit;
  c.sigma = sigma;
  c.weight = 1.0 / sigma;
  channels.push_back(c);
  return static_cast<int>(channels.size()) - 1;
}

double Core::lossScale() const {
  if (options.loss_scale > 0) return options.loss_scale;
  return options.loss == Loss::kCauchy ? kCauchyDefault : kHuberDefault;
}

ceres::LossFunction* Core::makeLoss() const {
  switch (options.loss) {
    case Loss::kNone: return nullptr;
    case Loss::kHuber: return new ceres::HuberLoss(options.loss_scale > 0 ? options.loss_scale : kHuberDefault);
    case Loss::kCauchy:
      return new ceres::CauchyLoss(options.loss_scale > 0 ? options.loss_scale : kCauchyDefault);
  }
  return nullptr;
}

namespace {

/// Raw (unweighted) residuals per channel and series, in time order.
std::vector<std::vector<std::vector<double>>> collectResiduals(Core& core) {
  if (core.raw_residuals) return core.raw_residuals();
  int n_series = 0;
  for (const BlockRecord& b : core.blocks) n_series = std::max(n_series, b.series + 1);
  std::vector<std::vector<std::vector<double>>> out(
      core.channels.size(), std::vector<std::vector<double>>(static_cast<std::size_t>(n_series)));
  std::vector<double> r;
  for (const BlockRecord& b : core.blocks) {
    r.assign(b.channel_of_residual.size(), 0.0);
    double cost = 0.0;
    if (!core.problem.EvaluateResidualBlock(b.id, false, &cost, r.data(), nullptr)) {
      throw std::runtime_error(
          "identification: a residual cannot be evaluated at the estimate (a cost function failed: "
          "a vehicle constant outside its valid range, or a window that does not integrate)");
    }
    for (std::size_t i = 0; i < r.size(); ++i) {
      const int c = b.channel_of_residual[i];
      out[static_cast<std::size_t>(c)][static_cast<std::size_t>(b.series)].push_back(
          r[i] / core.channels[static_cast<std::size_t>(c)].weight);
    }
  }
  return out;
}

/// RMS, robust sigma and correlation inflation of each channel.
void channelStatistics(Core& core, std::vector<ChannelStats>& stats, bool robust) {
  const auto res = collectResiduals(core);
  stats.clear();
  for (std::size_t c = 0; c < core.channels.size(); ++c) {
    std::vector<double> all, abs_all;
    for (const auto& s : res[c]) all.insert(all.end(), s.begin(), s.end());
    ChannelStats st;
    st.name = core.channels[c].name;
    st.unit = core.channels[c].unit;
    st.count = all.size();
    double ss = 0.0;
    for (double v : all) ss += v * v;
    st.rms = all.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(all.size()));
    for (double v : all) abs_all.push_back(std::abs(v));
    const double robust_sigma = kMadToSigma * median(abs_all);
    st.sigma = robust ? robust_sigma : st.rms;
    if (!(st.sigma > 0)) st.sigma = core.channels[c].sigma;  // a channel fitted exactly keeps its level
    st.correlation_inflation = inflation(res[c], kAutocorrelationClip * (robust_sigma > 0 ? robust_sigma : st.sigma));
    stats.push_back(st);
  }
}

/// The information matrix of the reported free parameters (scaled units),
/// the nuisance blocks Schur-complemented out. With `meat`, also the
/// sandwich's middle term over the residual blocks b (the output error's
/// windows, each with its own two nuisance blocks): sum_b g_b g_b^T with
/// g_b = J_b,c^T r_b - I_nc,b^T I_nn,b^-1 J_b,n^T r_b, the block's score for
/// the reported parameters c with its start state n profiled out (the same
/// elimination as the information's; at the estimate J_b,n^T r_b = 0, so
/// g_b is J_b,c^T r_b to the solver's tolerance).
Eigen::MatrixXd reducedInformation(Core& core, const std::vector<Param*>& free, Eigen::MatrixXd* meat = nullptr) {
  ceres::Problem::EvaluateOptions eo;
  for (Param* p : free) eo.parameter_blocks.push_back(p->x);
  std::vector<int> sizes(free.size(), 1);
  for (std::size_t i = 0; i < core.nuisance_blocks.size(); ++i) {
    if (core.problem.IsParameterBlockConstant(core.nuisance_blocks[i])) continue;
    eo.parameter_blocks.push_back(core.nuisance_blocks[i]);
    sizes.push_back(core.nuisance_sizes[i]);
  }
  eo.apply_loss_function = true;
  // The sandwich needs each row's block: the rows come in the order of
  // eo.residual_blocks, each block's residuals together.
  if (meat != nullptr) {
    if (core.blocks.size() != static_cast<std::size_t>(core.problem.NumResidualBlocks()))
      throw std::logic_error("identification: the sandwich needs every residual block recorded");
    for (const BlockRecord& b : core.blocks) eo.residual_blocks.push_back(b.id);
  }
  ceres::CRSMatrix crs;
  std::vector<double> residuals;
  double cost = 0.0;
  // Evaluate fails when a cost function does (central differences may step a
  // constant out of its valid range, for example a drag of 0 to -h): the
  // Jacobian is then not filled in and cannot be used.
  if (!core.problem.Evaluate(eo, &cost, meat != nullptr ? &residuals : nullptr, nullptr, &crs)) {
    throw std::runtime_error(
        "identification: the Jacobian cannot be evaluated at the estimate, so no covariance can be "
        "reported (a cost function failed there: a vehicle constant at the edge of its valid range, "
        "for example a free drag of 0 with numeric differentiation, or a window that does not integrate)");
  }
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(crs.values.size());
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      trip.emplace_back(r, crs.cols[static_cast<std::size_t>(k)], crs.values[static_cast<std::size_t>(k)]);
  Eigen::SparseMatrix<double> J(crs.num_rows, crs.num_cols);
  J.setFromTriplets(trip.begin(), trip.end());
  const Eigen::SparseMatrix<double> I = (J.transpose() * J).pruned();
  const int p = static_cast<int>(free.size());
  Eigen::MatrixXd S = Eigen::MatrixXd(I.block(0, 0, p, p));
  // Nuisance blocks: Ceres orders the columns as eo.parameter_blocks; the
  // start states of one window (two blocks) couple only with each other and
  // the constants, so each window is eliminated on its own (and, for the
  // sandwich, its elimination kept for its score).
  struct Eliminated {
    int offset, width;
    Eigen::MatrixXd Inc;
    Eigen::LDLT<Eigen::MatrixXd> ldlt;
  };
  std::vector<Eliminated> windows;
  std::vector<int> window_of_column(meat != nullptr ? static_cast<std::size_t>(crs.num_cols) : 0, -1);
  int offset = p;
  std::size_t i = free.size();
  while (i < sizes.size()) {
    int width = sizes[i];
    if (i + 1 < sizes.size()) width += sizes[i + 1];  // pose and velocity of one window
    const Eigen::MatrixXd Inn = Eigen::MatrixXd(I.block(offset, offset, width, width));
    Eigen::MatrixXd Inc = Eigen::MatrixXd(I.block(offset, 0, width, p));
    Eigen::LDLT<Eigen::MatrixXd> ldlt(Inn);
    S -= Inc.transpose() * ldlt.solve(Inc);
    if (meat != nullptr) {
      for (int c = offset; c < offset + width; ++c)
        window_of_column[static_cast<std::size_t>(c)] = static_cast<int>(windows.size());
      windows.push_back({offset, width, std::move(Inc), std::move(ldlt)});
    }
    offset += width;
    i += 2;
  }
  if (meat != nullptr) {
    *meat = Eigen::MatrixXd::Zero(p, p);
    int row = 0;
    for (const BlockRecord& b : core.blocks) {
      const int rows = static_cast<int>(b.channel_of_residual.size());
      Eigen::VectorXd g_c = Eigen::VectorXd::Zero(p);
      Eigen::VectorXd g_n;
      int window = -1;
      for (int r = row; r < row + rows; ++r)
        for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k) {
          const int col = crs.cols[static_cast<std::size_t>(k)];
          const double jr = crs.values[static_cast<std::size_t>(k)] * residuals[static_cast<std::size_t>(r)];
          if (col < p) {
            g_c(col) += jr;
            continue;
          }
          const int w = window_of_column[static_cast<std::size_t>(col)];
          if (window < 0) {
            window = w;
            g_n = Eigen::VectorXd::Zero(windows[static_cast<std::size_t>(w)].width);
          } else if (w != window) {
            throw std::logic_error("identification: a residual block spans two windows' start states");
          }
          g_n(col - windows[static_cast<std::size_t>(w)].offset) += jr;
        }
      if (window >= 0) {
        const Eliminated& e = windows[static_cast<std::size_t>(window)];
        g_c -= e.Inc.transpose() * e.ldlt.solve(g_n);
      }
      *meat += g_c * g_c.transpose();
      row += rows;
    }
    if (row != crs.num_rows) throw std::logic_error("identification: the sandwich's rows do not add up to the Jacobian's");
  }
  return 0.5 * (S + S.transpose());
}

const char* hint(const std::string& name) {
  if (name == "kappa") return "the yaw torque never varies enough: does the log excite yaw?";
  if (name == "k2" || name == "mass") return "thrust and mass enter the translation only as k2/m";
  if (name.rfind("accel_bias", 0) == 0) return "a constant bias and a constant thrust look alike in hover";
  if (name.rfind("actuator_c", 0) == 0)
    return "without rotor speeds the thrust is k2 (map output)^2: k2 and the map's scale are one direction";
  if (name == "motor_tau") return "the commands do not change fast enough for the motor lag to show";
  return "the data do not excite it";
}

}  // namespace

Report Core::solveAndReport(ceres::Solver::Options so) {
  if (solved) detail::throwInvalid("identification: Problem::solve() was already called");
  solved = true;
  Report rep;
  rep.method = methodName(method);
  rep.loss = lossName(options.loss);
  rep.integrator = integrator;
  rep.window = window;
  rep.preprocessing = preprocessing;
  rep.sources = sources;
  rep.samples = samples;
  rep.residuals = sample_residuals > 0 ? sample_residuals : static_cast<std::size_t>(problem.NumResiduals());
  so.max_num_iterations = options.max_iterations;
  so.minimizer_progress_to_stdout = options.verbose;
  so.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  const bool robust = options.loss != Loss::kNone;
  const bool irls = robust && before_pass && max_passes > 0;
  const int passes = irls ? max_passes : options.estimate_noise ? (robust ? 3 : 2) : 1;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solver::Summary summary;
  std::vector<ChannelStats> stats;
  std::vector<double> previous;
  if (irls && options.estimate_noise) {
    // The reweighting starts from the robust weights of the initial guess's
    // residuals, not from a least-squares pass: gross errors in a regressor
    // (telemetry glitches) can pull the least-squares fit into the basin of
    // a degenerate solution (on the Crazyflie, k2 near 0 with the gravity in
    // the accelerometer bias), from which a redescending loss does not
    // return, since there every residual looks alike. IRLS is a local
    // method; its start must be a point where the outliers stand out
    // (docs/identification.md, "Results").
    channelStatistics(*this, stats, robust);
    for (std::size_t c = 0; c < channels.size(); ++c) {
      channels[c].sigma = stats[c].sigma;
      channels[c].weight = 1.0 / stats[c].sigma;
    }
    before_pass();
  }
  for (int pass = 0; pass < passes; ++pass) {
    ceres::Solve(so, &problem, &summary);
    rep.iterations += static_cast<int>(summary.iterations.size()) - 1;
    ++rep.passes;
    if (irls) {
      // Converged when no free parameter moved by more than the tolerance
      // (relative to its scale: x = theta / theta_0 is O(1)).
      double change = previous.empty() ? std::numeric_limits<double>::infinity() : 0.0;
      for (std::size_t i = 0; i < params.size() && !previous.empty(); ++i)
        change = std::max(change, std::abs(*params[i]->x - previous[i]));
      previous.clear();
      for (const auto& p : params) previous.push_back(*p->x);
      if (pass >= 2 && change < pass_tolerance) break;
    }
    if (pass + 1 < passes) {
      if (options.estimate_noise) {
        channelStatistics(*this, stats, robust);
        for (std::size_t c = 0; c < channels.size(); ++c) {
          channels[c].sigma = stats[c].sigma;
          channels[c].weight = 1.0 / stats[c].sigma;
        }
      }
      if (before_pass) before_pass();
    }
  }
  // Robust-then-refit (EquationErrorOptions::refit_inliers): the outliers
  // flagged at the robust estimate with its robust noise levels, then least
  // squares on the rest, whose noise levels are the inliers' RMS.
  bool robust_stats = robust;
  if (irls && refit) {
    channelStatistics(*this, stats, true);
    for (std::size_t c = 0; c < channels.size(); ++c) {
      if (options.estimate_noise) channels[c].sigma = stats[c].sigma;
      channels[c].weight = 1.0 / channels[c].sigma;
    }
    const RefitResult rr = refit();
    rep.refit = true;
    rep.rejected_samples = rr.rejected_samples;
    rep.rejected_residuals = rr.rejected_residuals;
    rep.refit_cutoff = rr.cutoff;
    robust_stats = false;
    // The noise levels and the weighted least-squares estimate are solved
    // for together: passes until no free parameter moves by more than
    // pass_tolerance (a robust start far from the estimate, with its noise
    // levels, needs more than the two of a plain least-squares fit).
    const int refit_passes = options.estimate_noise ? kMaxRefitPasses : 1;
    bool settled = refit_passes == 1;
    double last_change = 0.0;
    for (int pass = 0; pass < refit_passes; ++pass) {
      if (pass > 0) {
        channelStatistics(*this, stats, false);
        for (std::size_t c = 0; c < channels.size(); ++c) {
          channels[c].sigma = stats[c].sigma;
          channels[c].weight = 1.0 / stats[c].sigma;
        }
      }
      std::vector<double> before;
      for (const auto& p : params) before.push_back(*p->x);
      ceres::Solve(so, &problem, &summary);
      rep.iterations += static_cast<int>(summary.iterations.size()) - 1;
      ++rep.passes;
      double change = 0.0;
      for (std::size_t i = 0; i < params.size(); ++i) change = std::max(change, std::abs(*params[i]->x - before[i]));
      last_change = change;
      if (pass >= 1 && change < pass_tolerance) {
        settled = true;
        break;
      }
    }
    if (!settled) {  // said in the report, not hidden behind Ceres' "converged" of the last pass
      std::ostringstream note;
      note << "refit: the estimate still moved by " << last_change << " after " << refit_passes
           << " passes of fit and inlier noise levels (tolerance " << pass_tolerance << ")";
      rep.notes.push_back(note.str());
    }
  }
  rep.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
                    summary.message;
  rep.converged = summary.termination_type == ceres::CONVERGENCE;
  channelStatistics(*this, stats, robust_stats);
  rep.channels = stats;
  if (!options.estimate_noise)
    for (std::size_t c = 0; c < channels.size(); ++c) {
      rep.channels[c].sigma = channels[c].sigma;
      rep.channels[c].correlation_inflation = 1.0;
    }

  // Covariance with the noise levels (and their inflation) as weights. The
  // sandwich takes the weights the estimate was solved with (its estimating
  // equations), and needs no inflation: the colour is in its middle term.
  const std::vector<Channel> solve_channels = channels;
  for (std::size_t c = 0; c < channels.size() && !block_sandwich; ++c) {
    channels[c].sigma = rep.channels[c].sigma * rep.channels[c].correlation_inflation;
    channels[c].weight = 1.0 / channels[c].sigma;
  }
  std::vector<Param*> free;
  for (const auto& p : params)
    if (p->free && problem.HasParameterBlock(p->x)) free.push_back(p.get());
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
  std::vector<bool> in_null(static_cast<std::size_t>(n), false);
  Eigen::MatrixXd meat;
  if (n > 0) {
    const Eigen::MatrixXd S = reducedInformation(*this, free, block_sandwich ? &meat : nullptr);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
    const Eigen::VectorXd lambda = eig.eigenvalues();
    // SelfAdjointEigenSolver sorts the eigenvalues in increasing order
    const double lmax = std::max(lambda(n - 1), std::numeric_limits<double>::min());
    rep.reciprocal_condition = std::max(lambda(0), 0.0) / lmax;
    bool ceres_ok = false;
    if (covariance_from_information && rep.reciprocal_condition >= options.min_reciprocal_condition) {
      // S^-1 from its eigendecomposition (well conditioned here).
      cov = eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
      ceres_ok = true;
    } else if (rep.reciprocal_condition >= options.min_reciprocal_condition) {
      ceres::Covariance::Options co;
      co.algorithm_type = nuisance_blocks.empty() ? ceres::DENSE_SVD : ceres::SPARSE_QR;
      co.min_reciprocal_condition_number = options.min_reciprocal_condition;
      ceres::Covariance covariance(co);
      std::vector<std::pair<const double*, const double*>> pairs;
      for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b) pairs.emplace_back(free[static_cast<std::size_t>(a)]->x, free[static_cast<std::size_t>(b)]->x);
      ceres_ok = covariance.Compute(pairs, &problem);
      if (ceres_ok) {
        for (int a = 0; a < n; ++a)
          for (int b = a; b < n; ++b) {
            double v = 0.0;
            covariance.GetCovarianceBlock(free[static_cast<std::size_t>(a)]->x, free[static_cast<std::size_t>(b)]->x, &v);
            cov(a, b) = cov(b, a) = v;
          }
      }
    }
    if (!ceres_ok) {
      rep.rank_deficient = true;
      // Name the parameters of every direction below the threshold (at
      // least the smallest one, which made ceres::Covariance fail).
      std::vector<std::string> dirs;
      for (int k = 0; k < n; ++k) {
        if (k > 0 && lambda(k) / lmax >= options.min_reciprocal_condition) break;
        const Eigen::VectorXd v = eig.eigenvectors().col(k);
        std::string names, combo;
        for (int j = 0; j < n; ++j) {
          if (std::abs(v(j)) < kNullSpaceComponent) continue;
          in_null[static_cast<std::size_t>(j)] = true;
          names += (names.empty() ? "" : ", ") + free[static_cast<std::size_t>(j)]->name;
          combo += (combo.empty() ? "" : (v(j) < 0 ? " - " : " + ")) + fmt(combo.empty() ? v(j) : std::abs(v(j))) +
                   " d" + free[static_cast<std::size_t>(j)]->name + "/" + free[static_cast<std::size_t>(j)]->name;
        }
        dirs.push_back("rank-deficient: " + names + " cannot be told apart from these data: the relative change " +
                       combo + " leaves the residuals unchanged (eigenvalue ratio " + fmt(std::max(lambda(k), 0.0) / lmax) +
                       " < " + fmt(options.min_reciprocal_condition) + ")");
      }
      rep.identifiability.insert(rep.identifiability.end(), dirs.begin(), dirs.end());
      // The others through the pseudo-inverse (the null space dropped).
      Eigen::VectorXd inv = Eigen::VectorXd::Zero(n);
      for (int k = 0; k < n; ++k)
        if (lambda(k) / lmax >= options.min_reciprocal_condition) inv(k) = 1.0 / lambda(k);
      cov = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    }
    if (block_sandwich) {
      // S^-1 M S^-1 with the small-sample factor G/(G-1) of the cluster-robust
      // covariance (CR1; Cameron & Miller 2015, "A practitioner's guide to
      // cluster-robust inference", without the (N-1)/(N-K) factor: the start
      // states nested in the windows are not counted in K, and the reported
      // constants are a few against thousands of residuals). The null space
      // (pseudo-inverse) stays out. G >= 2: Problem::outputError refuses fewer.
      const int clusters = static_cast<int>(blocks.size());
      const double small_sample = static_cast<double>(clusters) / static_cast<double>(clusters - 1);
      cov = small_sample * (cov * meat * cov);
      cov = 0.5 * (cov + cov.transpose());
      rep.covariance = "window sandwich";
      rep.covariance_clusters = clusters;
    }
  }
  channels = solve_channels;

  // Estimates, verdicts, correlations.
  for (const auto& p : params) {
    if (!p->free || !problem.HasParameterBlock(p->x)) continue;
    const int j = static_cast<int>(std::find(free.begin(), free.end(), p.get()) - free.begin());
    Estimate e;
    e.name = p->name;
    e.unit = p->unit;
    e.initial = p->initial;
    e.value = p->value();
    e.sigma = std::sqrt(std::max(cov(j, j), 0.0)) * p->scale;
    if (in_null[static_cast<std::size_t>(j)]) {
      e.identifiable = false;
      e.sigma = std::numeric_limits<double>::quiet_NaN();
      e.note = "in the null space of the information matrix (rank-deficient)";
    } else if (p->positive && *p->x <= kPositiveLowerBound * (1 + 1e-9)) {
      e.identifiable = false;
      e.note = "at its lower bound (" + fmt(kPositiveLowerBound * p->scale) + "): " + hint(p->name);
    } else if (p->positive && !(e.sigma <= options.max_relative_sigma * std::abs(e.value))) {
      e.identifiable = false;
      e.note = "standard deviation " + fmt(e.sigma) + " is " + fmt(e.sigma / std::abs(e.value)) +
               " of the value (above " + fmt(options.max_relative_sigma) + "): " + hint(p->name);
    }
    if (!e.identifiable && !in_null[static_cast<std::size_t>(j)])
      rep.identifiability.push_back(e.name + ": not identifiable: " + e.note);
    rep.estimates.push_back(e);
  }
  rep.correlation = Eigen::MatrixXd::Identity(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (a != b) rep.correlation(a, b) = cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double r = rep.correlation(a, b);
      if (std::isfinite(r) && std::abs(r) > options.max_correlation &&
          !(in_null[static_cast<std::size_t>(a)] && in_null[static_cast<std::size_t>(b)]))
        rep.identifiability.push_back("badly conditioned: correlation(" + free[static_cast<std::size_t>(a)]->name + ", " +
                                      free[static_cast<std::size_t>(b)]->name + ") = " + fmt(r) + " (|r| > " +
                                      fmt(options.max_correlation) + ")");
    }
  rep.solve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

quad::VehicleParams Core::identifiedVehicle() const {
  quad::VehicleParams v = vehicle;
  const auto val = [&](const char* name, double fallback) {
    const Param* p = find(name);
    return p != nullptr ? p->value() : fallback;
  };
  const double kappa = val("kappa", vehicle.kappa());
  v.k2 = val("k2", vehicle.k2);
  v.k1 = kappa * v.k2;
  v.mass = val("mass", vehicle.mass);
  v.inertia = Eigen::Vector3d(val("Jxx", vehicle.inertia(0)), val("Jyy", vehicle.inertia(1)),
                              val("Jzz", vehicle.inertia(2)));
  v.linear_drag = Eigen::Vector3d(val("drag_x", vehicle.linear_drag(0)), val("drag_y", vehicle.linear_drag(1)),
                                  val("drag_z", vehicle.linear_drag(2)));
  v.motor_time_constant = val("motor_tau", vehicle.motor_time_constant);
  v.validate();
  return v;
}

}  // namespace internal

Problem::Problem(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Problem::Problem(Problem&&) noexcept = default;
Problem& Problem::operator=(Problem&&) noexcept = default;
Problem::~Problem() = default;

Solution Problem::solve() {
  if (!impl_) detail::throwInvalid("identification: solve() on a moved-from Problem");
  ceres::Solver::Options so;
  // Few parameters and many residuals (equation error, stand): the normal
  // equations (p x p) are far cheaper than a QR of the tall Jacobian.
  so.linear_solver_type = impl_->core.nuisance_blocks.empty() ? ceres::DENSE_NORMAL_CHOLESKY : ceres::SPARSE_SCHUR;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  Solution s;
  s.report = impl_->core.solveAndReport(so);
  try {
    s.vehicle = impl_->core.identifiedVehicle();
  } catch (const InvalidArgument& e) {
    // The estimates do not make a valid vehicle (a rotor-speed limit below
    // the new hover speed, inertias off the triangle inequality): say so and
    // keep the input vehicle.
    s.vehicle = impl_->core.vehicle;
    s.vehicle_valid = false;
    s.report.identifiability.push_back(std::string("the estimates do not make a valid vehicle: ") + e.what());
  }
  s.actuator_map = impl_->actuator_map;
  if (s.actuator_map) {
    std::ostringstream os;
    os.precision(6);
    const FittedActuatorMap& m = *s.actuator_map;
    os << "actuator map (rotor speed [rad/s] of x = pwm/" << m.map.command_scale << " * vbat, " << m.samples
       << " samples, RMS " << m.rms << " rad/s):";
    for (std::size_t j = 0; j < m.map.coefficients.size(); ++j)
      os << " c" << j << " = " << m.map.coefficients[j] << " +- " << m.sigma[j] << ";";
    s.report.notes.push_back(os.str());
  }
  return s;
}

}  // namespace liedyn::ident
