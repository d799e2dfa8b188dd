// Every numerical tolerance and iteration cap of crush::stats in one place, each with its meaning and unit.
#pragma once

namespace crush::stats::tol {

// Confidence level used when a caller does not give one. Unit: probability.
inline constexpr double kDefaultConfidence = 0.95;

// Relative spread below which a set of values counts as constant (all x equal in a line fit, zero variance
// of ln x, ...): spread <= kRelativeSpread * max(|value|, 1). Unit: ratio.
inline constexpr double kRelativeSpread = 1e-12;

// Root finders (power-law exponent, Weibull shape): stop when the bracket is narrower than
// kRootAbs + kRootRel * |root|. Units: those of the root (exponent / shape, dimensionless).
inline constexpr double kRootAbs = 1e-12;
inline constexpr double kRootRel = 1e-12;
inline constexpr int kRootMaxIterations = 200;

// Bracket expansion for root finders: the bracket grows by this factor per step, at most this many steps.
inline constexpr double kBracketGrowth = 2.0;
inline constexpr int kBracketMaxSteps = 200;

// 1-D minimiser (Brent) for the data-collapse exponent and profile likelihoods: stop when the bracket is
// narrower than kMinimizerAbs + kMinimizerRel * |x|. A minimum is located only to ~sqrt(machine epsilon)
// ~ 1e-8 relative (the function is flat to rounding there), so the tolerance must sit above that.
// Unit: that of the minimised variable.
inline constexpr double kMinimizerAbs = 1e-6;
inline constexpr double kMinimizerRel = 1e-6;
inline constexpr int kMinimizerMaxIterations = 200;

// Nelder-Mead (2-D truncated log-normal MLE in (mu, ln sigma)): stop when the simplex size is below this.
// -ln L ~ 1e4 for 1e4 points is resolved to ~1e-12 relative, which limits the resolution in the parameters to
// ~1e-8; 1e-6 is far below any standard error we meet. Unit: ln-size units (mu, ln sigma dimensionless).
inline constexpr double kSimplexSize = 1e-6;
inline constexpr int kSimplexMaxIterations = 5000;

// Series expansion threshold for the truncated power law moments in s = (alpha - 1) ln(x_max/x_min):
// for |s| below this the closed forms 1/s - 1/expm1(s) lose digits to cancellation, so a Taylor series is
// used (its truncation error there is below 1e-16 relative). Unit: dimensionless.
inline constexpr double kPowerLawSeriesThreshold = 1e-3;

// Kolmogorov series Q_KS(lambda) = 2 sum (-1)^(j-1) exp(-2 j^2 lambda^2): stop when a term is below this.
inline constexpr double kKolmogorovSeriesTerm = 1e-16;
inline constexpr int kKolmogorovMaxTerms = 100;

// Model CDF values are clamped to [kCdfClamp, 1 - kCdfClamp] before taking logs in Anderson-Darling, so that
// a point outside the model's support gives a huge but finite statistic instead of inf. Unit: probability.
inline constexpr double kCdfClamp = 1e-300;

}  // namespace crush::stats::tol
