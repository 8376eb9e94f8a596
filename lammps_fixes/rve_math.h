/* -*- c++ -*- ----------------------------------------------------------
   rvelab: small dense 3x3 and quaternion helpers for the rve fix styles.
   Matrices are row-major double[9]; quaternions are (w, x, y, z).
   The LAMMPS wheel ships no math_extra.h, so the few operations the fixes
   need live here.
------------------------------------------------------------------------- */

#ifndef RVELAB_RVE_MATH_H
#define RVELAB_RVE_MATH_H

#include <cmath>

namespace RVEMath {

inline void identity3(double *a)
{
  for (int i = 0; i < 9; i++) a[i] = (i % 4 == 0) ? 1.0 : 0.0;
}

inline double det3(const double *a)
{
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
      a[2] * (a[3] * a[7] - a[4] * a[6]);
}

// inverse of a; returns the determinant (caller checks it is nonzero)
inline double invert3(const double *a, double *ainv)
{
  const double d = det3(a);
  const double s = 1.0 / d;
  ainv[0] = s * (a[4] * a[8] - a[5] * a[7]);
  ainv[1] = s * (a[2] * a[7] - a[1] * a[8]);
  ainv[2] = s * (a[1] * a[5] - a[2] * a[4]);
  ainv[3] = s * (a[5] * a[6] - a[3] * a[8]);
  ainv[4] = s * (a[0] * a[8] - a[2] * a[6]);
  ainv[5] = s * (a[2] * a[3] - a[0] * a[5]);
  ainv[6] = s * (a[3] * a[7] - a[4] * a[6]);
  ainv[7] = s * (a[1] * a[6] - a[0] * a[7]);
  ainv[8] = s * (a[0] * a[4] - a[1] * a[3]);
  return d;
}

inline void matmul3(const double *a, const double *b, double *c)
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

inline void matvec3(const double *a, const double *x, double *y)
{
  for (int i = 0; i < 3; i++) y[i] = a[3 * i] * x[0] + a[3 * i + 1] * x[1] + a[3 * i + 2] * x[2];
}

// c = a * b^T
inline void matmul3_bt(const double *a, const double *b, double *c)
{
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      c[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
}

// rotation R of the polar decomposition F = R U (det F > 0), by Higham's
// scaled Newton iteration R <- (g R + R^-T / g) / 2, which converges quadratically
inline void polar_rotation3(const double *f, double *r)
{
  double rinv[9], next[9];
  for (int i = 0; i < 9; i++) r[i] = f[i];
  for (int it = 0; it < 100; it++) {
    const double d = invert3(r, rinv);
    const double g = std::pow(std::fabs(1.0 / d), 1.0 / 3.0);
    double change = 0.0;
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        next[3 * i + j] = 0.5 * (g * r[3 * i + j] + rinv[3 * j + i] / g);
        change = std::fmax(change, std::fabs(next[3 * i + j] - r[3 * i + j]));
      }
    for (int i = 0; i < 9; i++) r[i] = next[i];
    if (change < 1.0e-15) break;
  }
}

// unit quaternion of a proper rotation matrix (Shepperd's method)
inline void quat_from_matrix(const double *r, double *q)
{
  const double tr = r[0] + r[4] + r[8];
  if (tr >= r[0] && tr >= r[4] && tr >= r[8]) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q[0] = 0.25 * s;
    q[1] = (r[7] - r[5]) / s;
    q[2] = (r[2] - r[6]) / s;
    q[3] = (r[3] - r[1]) / s;
  } else if (r[0] >= r[4] && r[0] >= r[8]) {
    const double s = 2.0 * std::sqrt(1.0 + r[0] - r[4] - r[8]);
    q[0] = (r[7] - r[5]) / s;
    q[1] = 0.25 * s;
    q[2] = (r[1] + r[3]) / s;
    q[3] = (r[2] + r[6]) / s;
  } else if (r[4] >= r[8]) {
    const double s = 2.0 * std::sqrt(1.0 - r[0] + r[4] - r[8]);
    q[0] = (r[2] - r[6]) / s;
    q[1] = (r[1] + r[3]) / s;
    q[2] = 0.25 * s;
    q[3] = (r[5] + r[7]) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 - r[0] - r[4] + r[8]);
    q[0] = (r[3] - r[1]) / s;
    q[1] = (r[2] + r[6]) / s;
    q[2] = (r[5] + r[7]) / s;
    q[3] = 0.25 * s;
  }
}

// unit quaternion (w >= 0) of the rotation R of the polar decomposition F = R U;
// in 2D the in-plane rotation angle atan2(F21 - F12, F11 + F22), which is exact there
inline void polar_quaternion(const double *f, int dim, double *q)
{
  if (dim == 2) {
    const double phi = std::atan2(f[3] - f[1], f[0] + f[4]);
    q[0] = std::cos(0.5 * phi);
    q[1] = q[2] = 0.0;
    q[3] = std::sin(0.5 * phi);
  } else {
    double r[9];
    polar_rotation3(f, r);
    quat_from_matrix(r, q);
  }
  if (q[0] < 0.0)
    for (int c = 0; c < 4; c++) q[c] = -q[c];
}

// c = a b (Hamilton product)
inline void quat_mul(const double *a, const double *b, double *c)
{
  c[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  c[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  c[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  c[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

// c = a b^* (relative rotation that takes b to a)
inline void quat_mul_conj(const double *a, const double *b, double *c)
{
  const double bc[4] = {b[0], -b[1], -b[2], -b[3]};
  quat_mul(a, bc, c);
}

// out <- exp(dt omega / 2) q: exact rotation by a spatial angular velocity held
// constant over the step; renormalised once round-off has drifted |q|^2 by 1e-13
// (out may be q). Small half-angles h (the usual case) use the series of cos h
// and sin(h)/h, exact to round-off for h < 1e-3 (first neglected term h^6/720),
// in Horner form with multiplications only (it runs for every frame atom every
// step; the factors of dt are loop invariants once inlined).
inline void quat_advance(const double *q, const double *omega, double dt, double *out)
{
  const double wx = omega[0], wy = omega[1], wz = omega[2];
  const double q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3];
  const double w2 = wx * wx + wy * wy + wz * wz;
  if (w2 == 0.0) {
    out[0] = q0, out[1] = q1, out[2] = q2, out[3] = q3;
    return;
  }
  const double h2 = w2 * (0.25 * dt * dt);
  double c, s;    // cos h and sin(h) / |omega|
  if (h2 < 1.0e-6) {
    constexpr double i6 = 1.0 / 6.0, i24 = 1.0 / 24.0, i120 = 1.0 / 120.0;
    c = 1.0 - h2 * (0.5 - h2 * i24);
    s = (0.5 * dt) * (1.0 - h2 * (i6 - h2 * i120));
  } else {
    const double w = std::sqrt(w2), half = 0.5 * w * dt;
    c = std::cos(half);
    s = std::sin(half) / w;
  }
  // (c, s omega) q, the Hamilton product written out
  const double sx = s * wx, sy = s * wy, sz = s * wz;
  const double o0 = c * q0 - (sx * q1 + sy * q2 + sz * q3);
  const double o1 = c * q1 + sx * q0 + (sy * q3 - sz * q2);
  const double o2 = c * q2 + sy * q0 + (sz * q1 - sx * q3);
  const double o3 = c * q3 + sz * q0 + (sx * q2 - sy * q1);
  const double n2 = o0 * o0 + o1 * o1 + o2 * o2 + o3 * o3;
  const double n = std::fabs(n2 - 1.0) > 1.0e-13 ? 1.0 / std::sqrt(n2) : 1.0;
  out[0] = o0 * n;
  out[1] = o1 * n;
  out[2] = o2 * n;
  out[3] = o3 * n;
}

inline void quat_advance(double *q, const double *omega, double dt)
{
  quat_advance(q, omega, dt, q);
}

// exact rotation penalty c = eps (1 - cos theta) = 2 eps (1 - w^2) of a relative
// rotation qrel = (w, v); torque -dc/dphi = -2 eps w v. Returns c, adds the
// torque, and stores |v|^2 = sin^2(theta/2), which grows with theta in [0, pi]
// (rotation_angle() turns it into theta once, for the output).
inline double rotation_penalty(const double *qrel, double eps, double *torque, double &sin2_half)
{
  const double w = qrel[0];
  for (int i = 0; i < 3; i++) torque[i] -= 2.0 * eps * w * qrel[i + 1];
  sin2_half = qrel[1] * qrel[1] + qrel[2] * qrel[2] + qrel[3] * qrel[3];
  return 2.0 * eps * (1.0 - w * w);
}

// rotation angle in [0, pi] from sin^2(theta/2)
inline double rotation_angle(double sin2_half)
{
  return 2.0 * std::asin(std::sqrt(std::fmin(1.0, sin2_half)));
}

}    // namespace RVEMath

#endif
