#pragma once
// Anderson acceleration (Anderson 1965; Walker & Ni 2011, "type II") of a fixed-point iteration x <- G(x).
// Given the last iterate x_k and its image g_k = G(x_k), with f_k = g_k - x_k, it keeps the differences of
// the last `memory` images and residuals, dG_j = g_{j+1} - g_j and dF_j = f_{j+1} - f_j, and proposes
//   x_{k+1} = g_k - dG gamma,   gamma = argmin |f_k - dF gamma|_2
// (a least-squares solve by column-pivoting QR, so collinear columns are dropped, not divided by). With no
// history yet, the proposal is g_k itself. The caller decides whether to accept a proposal (prox_newton.cpp
// keeps the plain image when the proposal does not lower the error) and calls reset() when the map changes.
// Deterministic: the same inputs give the same bits.
#include <deque>

#include <Eigen/Core>
#include <Eigen/QR>

namespace crush {
namespace detail {

class AndersonAcceleration {
 public:
  explicit AndersonAcceleration(int memory) : memory_(memory < 0 ? 0 : memory) {}

  int memory() const { return memory_; }
  int history() const { return static_cast<int>(dg_.size()); }

  // Forgets every earlier pair (the next call proposes g itself).
  void reset() {
    dg_.clear();
    df_.clear();
    g_prev_.resize(0);
    f_prev_.resize(0);
  }

  // Records (x, g = G(x)) and writes the proposal to `out`. Returns true when `out` is an extrapolation
  // (history of at least one pair), false when it is g itself. A size change of x resets the history.
  bool propose(const Eigen::VectorXd& x, const Eigen::VectorXd& g, Eigen::VectorXd& out) {
    const Eigen::VectorXd f = g - x;
    if (g_prev_.size() != g.size()) reset();
    if (memory_ > 0 && g_prev_.size() == g.size()) {
      dg_.push_back(g - g_prev_);
      df_.push_back(f - f_prev_);
      if (static_cast<int>(dg_.size()) > memory_) {
        dg_.pop_front();
        df_.pop_front();
      }
    }
    g_prev_ = g;
    f_prev_ = f;
    if (dg_.empty()) {
      out = g;
      return false;
    }
    const Eigen::Index n = g.size();
    const int h = history();
    Eigen::MatrixXd dF(n, h), dG(n, h);
    for (int j = 0; j < h; ++j) {
      dF.col(j) = df_[static_cast<std::size_t>(j)];
      dG.col(j) = dg_[static_cast<std::size_t>(j)];
    }
    const Eigen::VectorXd gamma = dF.colPivHouseholderQr().solve(f);
    if (!gamma.allFinite()) {
      out = g;
      return false;
    }
    out = g - dG * gamma;
    return true;
  }

 private:
  int memory_;
  std::deque<Eigen::VectorXd> dg_, df_;
  Eigen::VectorXd g_prev_, f_prev_;
};

}  // namespace detail
}  // namespace crush
