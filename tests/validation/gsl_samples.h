// Test helpers: synthetic samples from GSL's generators (gsl_rng_mt19937 with fixed seeds), so every
// statistical test sees the same numbers on every run.
#pragma once

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <functional>
#include <memory>
#include <vector>

namespace crush::stats::testing {

class GslRng {
 public:
  explicit GslRng(unsigned long seed) : rng_(gsl_rng_alloc(gsl_rng_mt19937), &gsl_rng_free) {
    gsl_rng_set(rng_.get(), seed);
  }
  gsl_rng* get() const { return rng_.get(); }

  std::vector<double> draw(std::size_t n, const std::function<double(gsl_rng*)>& one) const {
    std::vector<double> v(n);
    for (double& e : v) e = one(rng_.get());
    return v;
  }
  std::vector<double> lognormal(std::size_t n, double mu, double sigma) const {
    return draw(n, [=](gsl_rng* r) { return gsl_ran_lognormal(r, mu, sigma); });
  }
  // Pareto with density ~ x^-alpha on [x_min, inf): gsl_ran_pareto(a, b) has density a b^a / x^(a+1).
  std::vector<double> power_law(std::size_t n, double alpha, double x_min) const {
    return draw(n, [=](gsl_rng* r) { return gsl_ran_pareto(r, alpha - 1.0, x_min); });
  }
  std::vector<double> gaussian(std::size_t n, double mean, double sd) const {
    return draw(n, [=](gsl_rng* r) { return mean + gsl_ran_gaussian(r, sd); });
  }
  std::vector<double> uniform(std::size_t n) const {
    return draw(n, [](gsl_rng* r) { return gsl_rng_uniform_pos(r); });
  }
  // gsl_ran_weibull(a = scale, b = shape).
  std::vector<double> weibull(std::size_t n, double shape, double scale) const {
    return draw(n, [=](gsl_rng* r) { return gsl_ran_weibull(r, scale, shape); });
  }

 private:
  std::unique_ptr<gsl_rng, decltype(&gsl_rng_free)> rng_;
};

}  // namespace crush::stats::testing
