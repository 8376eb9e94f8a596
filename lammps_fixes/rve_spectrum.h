/* -*- c++ -*- ----------------------------------------------------------
   rvelab: largest eigenvalues of the penalty stiffness operators, for the
   stability guard (omega_max dt < 2) and the default penalties.

   For a penalty stiffness K and masses m, an explicit step is stable if
   dt^2 lambda_max(M^-1/2 K M^-1/2) < 4. The operators here are small:
   a link graph falls apart into components of a few atoms (a face pair,
   an edge or corner star), and the traction operator reduces to a
   dim x dim Gram matrix.
------------------------------------------------------------------------- */

#ifndef RVELAB_RVE_SPECTRUM_H
#define RVELAB_RVE_SPECTRUM_H

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

namespace RVESpectrum {

// largest eigenvalue of a symmetric n x n matrix a (row-major, destroyed), cyclic Jacobi
inline double sym_lambda_max(std::vector<double> &a, int n)
{
  for (int sweep = 0; sweep < 100; sweep++) {
    double off = 0.0, diag = 0.0;
    for (int p = 0; p < n; p++) {
      diag += a[p * n + p] * a[p * n + p];
      for (int q = p + 1; q < n; q++) off += a[p * n + q] * a[p * n + q];
    }
    if (off <= 1.0e-30 * diag || off == 0.0) break;
    for (int p = 0; p < n; p++)
      for (int q = p + 1; q < n; q++) {
        const double apq = a[p * n + q];
        if (apq == 0.0) continue;
        const double theta = 0.5 * (a[q * n + q] - a[p * n + p]) / apq;
        const double t = (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < n; k++) {    // columns p, q
          const double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; k++) {    // rows p, q
          const double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
      }
  }
  double lmax = -1.0e300;
  for (int p = 0; p < n; p++) lmax = std::max(lmax, a[p * n + p]);
  return lmax;
}

struct GraphResult {
  double lambda;      // largest eigenvalue (an upper bound if exact == false)
  bool exact;         // false if a component was too large for the dense solve
  int largest;        // size of the largest connected component
};

// lambda_max of the mass-weighted Laplacian D^-1/2 L D^-1/2 of a graph with
// unit edge weights, where D = diag(mass); edges are (i, j) node pairs.
// Components up to max_dense nodes are solved exactly, larger ones bounded
// by Gershgorin's theorem.
inline GraphResult graph_lambda_max(int n, const std::vector<std::pair<int, int>> &edges,
                                    const std::vector<double> &mass, int max_dense = 128)
{
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto &e : edges) parent[root(e.first)] = root(e.second);

  std::vector<std::vector<int>> members(n);
  for (int i = 0; i < n; i++) members[root(i)].push_back(i);
  std::vector<std::vector<int>> comp_edges(n);
  for (int e = 0; e < (int) edges.size(); e++) comp_edges[root(edges[e].first)].push_back(e);

  GraphResult res{0.0, true, 0};
  std::vector<int> local(n, -1);
  for (int c = 0; c < n; c++) {
    const int s = (int) members[c].size();
    if (s < 2) continue;
    res.largest = std::max(res.largest, s);
    for (int i = 0; i < s; i++) local[members[c][i]] = i;
    if (s <= max_dense) {
      std::vector<double> a(s * s, 0.0);
      for (int e : comp_edges[c]) {
        const int i = local[edges[e].first], j = local[edges[e].second];
        a[i * s + i] += 1.0;
        a[j * s + j] += 1.0;
        a[i * s + j] -= 1.0;
        a[j * s + i] -= 1.0;
      }
      for (int i = 0; i < s; i++)
        for (int j = 0; j < s; j++)
          a[i * s + j] /= std::sqrt(mass[members[c][i]] * mass[members[c][j]]);
      res.lambda = std::max(res.lambda, sym_lambda_max(a, s));
    } else {
      // Gershgorin: row sums of |entries| of the mass-weighted Laplacian
      std::vector<double> row(s, 0.0);
      for (int e : comp_edges[c]) {
        const int gi = edges[e].first, gj = edges[e].second;
        const int i = local[gi], j = local[gj];
        const double off = 1.0 / std::sqrt(mass[gi] * mass[gj]);
        row[i] += 1.0 / mass[gi] + off;
        row[j] += 1.0 / mass[gj] + off;
      }
      res.lambda = std::max(res.lambda, *std::max_element(row.begin(), row.end()));
      res.exact = false;
    }
  }
  return res;
}

}    // namespace RVESpectrum

#endif
