// Gaussian kernel density estimate, as scipy.stats.gaussian_kde with its
// default Scott bandwidth: h = std(x, ddof=1) * n^(-1/5). A degenerate
// sample (n < 2 or zero spread) uses h = 0.05 so that it still shows.
#pragma once

#include <vector>

namespace locomem::eval {

double ScottBandwidth(const std::vector<double>& samples);
/// Density at each point of `grid` (empty samples give zeros).
std::vector<double> GaussianKde(const std::vector<double>& samples, const std::vector<double>& grid);
/// `n` evenly spaced points from lo to hi inclusive.
std::vector<double> Linspace(double lo, double hi, int n);

}  // namespace locomem::eval
