/* -*- c++ -*- ----------------------------------------------------------
   rvelab: contact of two ellipses (or an ellipse and a plane) in 2D, for
   pair rve/ellipse and fix rve/ellipse/wall (doc/ellipses.md).

   Geometry. With d = c_B - c_A and h_E(n) = sqrt(n.S_E n) the support
   function of a centred ellipse, S_E = R diag(a^2, b^2) R^T, the penetration
   depth (shortest separating translation) is
       delta = min_phi f(phi),  f = h_A(n) + h_B(n) - d.n,  n = (cos phi, sin phi);
   the minimiser is the contact normal (from A to B), the deepest points are
   p_A = c_A + S_A n / h_A and p_B = c_B - S_B n / h_B on the common normal.
   Exact for the ellipse (no polygon): found by Newton steps on f'(phi) = 0,
   from the previous step's normal for a lasting contact, else from a scan.

   Law (the thesis's 4.15-4.29 and 5.1-5.4): normal P = c_p eps with the
   penetration measure eps = delta (measure depth) or eps = a / l (measure area:
   a the overlap area, here the lens of the two osculating circles at the
   contact, exact to first order in delta / rho; l = 2 (|r_A| + |r_B|));
   tangential T = c_t gamma_e with the Coulomb criterion
   |T| - P tan(rho) - h alpha <= 0 and linear hardening h, return mapping in
   one step; damping alpha_c c_p d(eps)/dt and alpha_c c_t d(gamma)/dt (the
   latter while sticking).
------------------------------------------------------------------------- */

#ifndef RVELAB_ELLIPSE_CONTACT_H
#define RVELAB_ELLIPSE_CONTACT_H

#include <cmath>

namespace RVEEllipse {

enum Measure { DEPTH = 0, AREA = 1 };

struct Law {
  double cp = 0.0, ct = 0.0;    // normal and tangential stiffness
  double mu = 0.0;              // tan(friction angle)
  double h = 0.0;               // linear hardening of the cohesion beta = h alpha
  double alpha_c = 0.0;         // contact damping factor: c_pv = alpha_c c_p, c_tv = alpha_c c_t
  int measure = DEPTH;
};

// S = R diag(a^2, b^2) R^T (xx, xy, yy) of an ellipse with semi-axes a, b whose
// a axis is the x axis of the body frame turned by quaternion q (w, x, y, z);
// only the in-plane part of the rotation is used
inline void shape_matrix(double a, double b, const double *q, double *s)
{
  const double c = 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]);    // R00
  const double sn = 2.0 * (q[1] * q[2] + q[0] * q[3]);         // R10
  const double norm = std::sqrt(c * c + sn * sn);
  const double cs = c / norm, ss = sn / norm;
  const double a2 = a * a, b2 = b * b;
  s[0] = a2 * cs * cs + b2 * ss * ss;
  s[1] = (a2 - b2) * cs * ss;
  s[2] = a2 * ss * ss + b2 * cs * cs;
}

inline double quad(const double *s, const double *u, const double *v)
{
  return u[0] * (s[0] * v[0] + s[1] * v[1]) + u[1] * (s[1] * v[0] + s[2] * v[1]);
}

struct Geometry {
  double depth;                // penetration depth delta (> 0: overlap)
  double phi;                  // angle of the normal
  double n[2];                 // unit normal from A to B
  double pa[2], pb[2];         // deepest points of A and B
  double rho_a, rho_b;         // radii of curvature at pa, pb
};

// f and its first two derivatives in phi
inline void penetration_function(const double *sa, const double *sb, const double *d, double phi,
                                 double &f, double &f1, double &f2)
{
  const double n[2] = {std::cos(phi), std::sin(phi)}, t[2] = {-n[1], n[0]};
  const double ha = std::sqrt(quad(sa, n, n)), hb = std::sqrt(quad(sb, n, n));
  const double ga = quad(sa, n, t), gb = quad(sb, n, t);
  const double dn = d[0] * n[0] + d[1] * n[1], dt = d[0] * t[0] + d[1] * t[1];
  f = ha + hb - dn;
  f1 = ga / ha + gb / hb - dt;
  f2 = (quad(sa, t, t) - ha * ha) / ha - ga * ga / (ha * ha * ha) + (quad(sb, t, t) - hb * hb) / hb -
      gb * gb / (hb * hb * hb) + dn;
}

static constexpr int SCAN = 16;            // directions of the scan for a new contact
static constexpr int MAX_NEWTON = 40;

// f at the unit normal n = (c, s)
inline double penetration_value(const double *sa, const double *sb, const double *d, double c, double s)
{
  const double n[2] = {c, s};
  return std::sqrt(quad(sa, n, n)) + std::sqrt(quad(sb, n, n)) - d[0] * c - d[1] * s;
}

// minimise f from phi (a lasting contact's normal) or, if guess is false, from
// the best of a scan; false as soon as some direction has f <= 0 (separated),
// with that direction's angle in sep (the next step tries it first)
inline bool penetration(const double *sa, const double *sb, const double *d, double phi, bool guess,
                        Geometry &g, double &sep)
{
  const double pi = 3.14159265358979323846;
  if (!guess) {
    // the scan turns the direction of d by 2 pi / SCAN at a time (no trigonometry)
    const double len = std::sqrt(d[0] * d[0] + d[1] * d[1]);
    double c = len > 0.0 ? d[0] / len : 1.0, s = len > 0.0 ? d[1] / len : 0.0;
    static const double cs = std::cos(2.0 * pi / SCAN), sn = std::sin(2.0 * pi / SCAN);
    double best = penetration_value(sa, sb, d, c, s);
    int kbest = 0;
    for (int k = 1; best > 0.0 && k < SCAN; k++) {
      const double c2 = c * cs - s * sn;
      s = s * cs + c * sn;
      c = c2;
      const double v = penetration_value(sa, sb, d, c, s);
      if (v < best) best = v, kbest = k;
    }
    phi = std::atan2(d[1], d[0]) + 2.0 * pi * kbest / SCAN;
    if (best <= 0.0) {
      sep = phi;
      return false;
    }
  }
  const double max_step = pi / SCAN;
  double f, f1, f2;
  penetration_function(sa, sb, d, phi, f, f1, f2);
  for (int it = 0; it < MAX_NEWTON; it++) {
    if (f <= 0.0) {
      sep = phi;
      return false;
    }
    double step = (f2 > 0.0) ? -f1 / f2 : (f1 > 0.0 ? -max_step : max_step);
    if (step > max_step) step = max_step;
    if (step < -max_step) step = -max_step;
    // converged: the error after this step is of order step^2 (Newton), below round-off
    if (f2 > 0.0 && std::fabs(step) < 1e-8) {
      phi += step;
      break;
    }
    // backtrack until f does not rise (Newton from far away may overshoot)
    double fn, f1n, f2n, p = phi + step;
    penetration_function(sa, sb, d, p, fn, f1n, f2n);
    for (int half = 0; half < 30 && fn > f && std::fabs(step) > 1e-15; half++) {
      step *= 0.5;
      p = phi + step;
      penetration_function(sa, sb, d, p, fn, f1n, f2n);
    }
    phi = p, f = fn, f1 = f1n, f2 = f2n;
  }
  phi = std::remainder(phi, 2.0 * pi);
  g.phi = phi;
  g.n[0] = std::cos(phi);
  g.n[1] = std::sin(phi);
  const double ha = std::sqrt(quad(sa, g.n, g.n)), hb = std::sqrt(quad(sb, g.n, g.n));
  g.depth = ha + hb - d[0] * g.n[0] - d[1] * g.n[1];
  if (g.depth <= 0.0) {
    sep = phi;
    return false;
  }
  g.pa[0] = (sa[0] * g.n[0] + sa[1] * g.n[1]) / ha;    // relative to c_A
  g.pa[1] = (sa[1] * g.n[0] + sa[2] * g.n[1]) / ha;
  g.pb[0] = -(sb[0] * g.n[0] + sb[1] * g.n[1]) / hb;   // relative to c_B
  g.pb[1] = -(sb[1] * g.n[0] + sb[2] * g.n[1]) / hb;
  const double deta = sa[0] * sa[2] - sa[1] * sa[1], detb = sb[0] * sb[2] - sb[1] * sb[1];
  g.rho_a = deta / (ha * ha * ha);    // a^2 b^2 / h^3
  g.rho_b = detb / (hb * hb * hb);
  return true;
}

// an ellipse and the half plane {x : (x - w).m <= 0} (the wall's outward normal m
// points into the free space); depth = h(m) - (c - w).m, normal from the wall to
// the ellipse is m, the deepest point of the ellipse c - S m / h(m)
inline bool wall_penetration(const double *s, const double *c, const double *w, const double *m,
                             Geometry &g)
{
  const double h = std::sqrt(quad(s, m, m));
  const double depth = h - ((c[0] - w[0]) * m[0] + (c[1] - w[1]) * m[1]);
  if (depth <= 0.0) return false;
  g.depth = depth;
  g.n[0] = m[0], g.n[1] = m[1];
  g.phi = std::atan2(m[1], m[0]);
  g.pb[0] = -(s[0] * m[0] + s[1] * m[1]) / h;    // the ellipse is B, relative to its centre
  g.pb[1] = -(s[1] * m[0] + s[2] * m[1]) / h;
  g.pa[0] = g.pa[1] = 0.0;
  g.rho_b = (s[0] * s[2] - s[1] * s[1]) / (h * h * h);
  g.rho_a = INFINITY;
  return true;
}

// the history of one contact: elastic tangential displacement and hardening variable
struct History {
  double gamma_e = 0.0;
  double alpha = 0.0;
};

struct Response {
  double fn;        // normal force magnitude (>= 0) on B along n
  double ft;        // tangential force on B along t = e3 x n
  double energy;    // elastic energy 1/2 c_p eps^2 + 1/2 c_t gamma_e^2
  double eps;       // penetration measure
};

// the force on B (and -that on A) for geometry g, branch lengths la, lb
// (|r_A|, |r_B|; la = 0 for a wall), relative velocity u = v_B,c - v_A,c at the
// contact; advances the history hist by dt when update is true
inline Response respond(const Law &law, const Geometry &g, double la, double lb, const double *u,
                        double dt, bool update, History &hist)
{
  Response r;
  double eps, deps;    // measure and d eps / d delta
  if (law.measure == AREA) {
    const double rho = std::isinf(g.rho_a) ? g.rho_b : g.rho_a * g.rho_b / (g.rho_a + g.rho_b);
    const double l = 2.0 * (la + lb);
    const double root = std::sqrt(2.0 * rho * g.depth);
    eps = 4.0 / 3.0 * root * g.depth / l;
    deps = 2.0 * root / l;
  } else {
    eps = g.depth;
    deps = 1.0;
  }
  const double t[2] = {-g.n[1], g.n[0]};
  const double approach = -(u[0] * g.n[0] + u[1] * g.n[1]);    // d delta / dt
  const double slip = u[0] * t[0] + u[1] * t[1];               // d gamma / dt of B against A
  const double p_el = law.cp * eps;
  double fn = p_el + law.alpha_c * law.cp * deps * approach;
  if (fn < 0.0) fn = 0.0;
  // tangential: the force on B opposes B's slip, -(c_t gamma_e + c_tv dgamma/dt); the
  // elastic predictor with its damping is returned onto the Coulomb cone, so the
  // force is continuous where sticking turns into sliding
  const double trial = hist.gamma_e + (update ? slip * dt : 0.0);
  const double damp = law.alpha_c * law.ct * slip;
  const double t_trial = law.ct * trial + damp;
  const double limit = p_el * law.mu + law.h * hist.alpha;
  double gamma_e = trial, alpha = hist.alpha, ft = -t_trial;
  const double phi = std::fabs(t_trial) - limit;
  if (phi > 0.0) {
    const double dl = phi / (law.ct + law.h);
    const double sign = t_trial > 0.0 ? 1.0 : -1.0;
    const double bound = limit + law.h * dl;    // the cone after hardening
    alpha += dl;
    ft = -sign * bound;
    gamma_e = law.ct > 0.0 ? (sign * bound - damp) / law.ct : 0.0;
  }
  if (update) {
    hist.gamma_e = gamma_e;
    hist.alpha = alpha;
  }
  r.fn = fn;
  r.ft = ft;
  r.eps = eps;
  r.energy = 0.5 * law.cp * eps * eps + 0.5 * law.ct * gamma_e * gamma_e;
  return r;
}

}    // namespace RVEEllipse

#endif
