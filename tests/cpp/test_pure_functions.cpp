// Unit tests of DEMSPH's stateless physics (no LAMMPS instance needed).
// Built by CMake as demsph_unit_tests and run by tests/test_cpp_units.py.
#include "demsph_clump.h"
#include "demsph_contact.h"
#include "demsph_drag.h"
#include "demsph_interp.h"
#include "demsph_kernel.h"
#include "demsph_membrane.h"
#include "demsph_servo.h"
#include "demsph_undrained.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <random>
#include <utility>

using namespace LAMMPS_NS::DEMSPH;

static int failures = 0, checks = 0;
static void check_close(const char *what, double got, double want, double rtol, double atol = 0.0)
{
  ++checks;
  if (!(std::fabs(got - want) <= atol + rtol * std::fabs(want))) {
    ++failures;
    std::printf("FAIL %s: got %.17g want %.17g\n", what, got, want);
  }
}

// Simpson quadrature of the union's disc integrals (independent of the closed forms)
static void union_numeric(double R, double a, double &V, double &ia, double &ip)
{
  const int n = 200000;    // even
  const double z0 = -(a + R), h = 2.0 * (a + R) / n;
  V = ia = ip = 0.0;
  for (int k = 0; k <= n; k++) {
    const double z = z0 + k * h;
    double r2 = R * R - (std::fabs(z) - a) * (std::fabs(z) - a);
    if (r2 < 0) r2 = 0;
    const double w = (k == 0 || k == n) ? 1.0 : ((k % 2) ? 4.0 : 2.0);
    V += w * PI * r2;
    ia += w * PI * r2 * r2 / 2.0;
    ip += w * (PI * r2 * r2 / 4.0 + PI * r2 * z * z);
  }
  V *= h / 3.0;
  ia *= h / 3.0;
  ip *= h / 3.0;
}

int main()
{
  // --- clump geometry
  const double R = 2.25e-3;
  for (double ov : {0.0, 0.2, 0.5, 0.8, 0.95}) {
    const double a = clump_half_length(2 * R, ov), l = 2 * a;
    const double vref = 2.0 * 4.0 / 3.0 * PI * R * R * R - PI / 12.0 * (4 * R + l) * (2 * R - l) * (2 * R - l);
    check_close("union volume vs doc/model.rst (section 1) formula", clump_volume(R, a), vref, 1e-13);
    double V, ia, ip, iax, iperp;
    union_numeric(R, a, V, ia, ip);
    clump_inertia_density(R, a, iax, iperp);
    check_close("union volume vs quadrature", clump_volume(R, a), V, 1e-8);
    check_close("axial inertia vs quadrature", iax, ia, 1e-7);
    check_close("perpendicular inertia vs quadrature", iperp, ip, 1e-7);
  }
  // single sphere: I = 2/5 m R^2 about any axis
  double ja, jp;
  clump_inertia_per_mass(R, 0.0, ja, jp);
  check_close("sphere inertia axial", ja, 0.4 * R * R, 1e-13);
  check_close("sphere inertia perp", jp, 0.4 * R * R, 1e-13);
  // Table 3 grain reference numbers (doc/model.rst, section 7)
  const double a80 = clump_half_length(4.5e-3, 0.8);
  check_close("Table 3 half length", a80, 0.45e-3, 1e-13);
  check_close("Table 3 mass", 2650.0 * clump_volume(R, a80), 1.6387e-4, 1e-4);
  check_close("grain volume of a clump atom", grain_volume(R + a80, a80), clump_volume(R, a80), 1e-15);
  check_close("grain volume of a sphere", grain_volume(R, 0.0), 4.0 / 3.0 * PI * R * R * R, 1e-15);
  clump_inertia_per_mass(R, a80, ja, jp);
  const double m = 2650.0 * clump_volume(R, a80);
  check_close("Table 3 Ia", m * ja, 3.495e-10, 2e-4);
  check_close("Table 3 Ip", m * jp, 4.270e-10, 2e-4);

  // --- contact law
  const ContactCoeffs c = {5e6, 4e6, 0.5, 0.0, 0.0};
  const double n[3] = {1, 0, 0};
  double s[3] = {0, 0, 0};
  ContactResult r;
  const double v0[3] = {0, 0, 0};
  linear_contact(n, 1e-4, v0, 1e-4, 1e-6, c, s, 1, 1, r);
  check_close("normal force kn delta", r.f[0], 500.0, 1e-14);
  check_close("energy 1/2 kn d^2", r.energy, 0.5 * 5e6 * 1e-8, 1e-14);
  // tangential increment: s += vt dt, Ft = -kt s
  const double vt[3] = {0.0, 0.3, 0.0};
  linear_contact(n, 1e-4, vt, 1e-4, 1e-6, c, s, 1, 1, r);
  check_close("spring increment", s[1], 0.3e-6, 1e-14);
  check_close("tangential force -kt s", r.f[1], -4e6 * 0.3e-6, 1e-14);
  // update = 0 leaves the spring untouched and reproduces the force
  double s_before = s[1];
  ContactResult r2;
  linear_contact(n, 1e-4, vt, 1e-4, 1e-6, c, s, 0, 1, r2);
  check_close("single(): spring unchanged", s[1], s_before, 0.0);
  check_close("single(): same force", r2.f[1], r.f[1], 1e-15);
  // Coulomb cap and rescaled spring: |Ft| = mu Fn, -kt s = Ft
  const double vfast[3] = {0.0, 0.0, 1000.0};
  linear_contact(n, 1e-4, vfast, 1e-4, 1e-6, c, s, 1, 1, r);
  check_close("Coulomb cap", std::hypot(r.f[1], r.f[2]), 0.5 * 500.0, 1e-13);
  check_close("spring rescaled to the cap", 4e6 * std::hypot(s[1], s[2]), 0.5 * 500.0, 1e-13);
  ++checks;
  if (!r.slip) { ++failures; std::printf("FAIL slip flag not set\n"); }
  // spring rotation into a new tangent plane keeps the magnitude
  double s2[3] = {0.0, 1e-6, 0.0};
  const double n2[3] = {std::sqrt(0.5), std::sqrt(0.5), 0.0};
  linear_contact(n2, 1e-4, v0, 1e-4, 1e-6, c, s2, 1, 1, r);
  check_close("rotated spring keeps length", std::sqrt(s2[0] * s2[0] + s2[1] * s2[1] + s2[2] * s2[2]), 1e-6, 1e-13);
  check_close("rotated spring is tangent", s2[0] * n2[0] + s2[1] * n2[1] + s2[2] * n2[2], 0.0, 0.0, 1e-20);  // round-off of a 1e-6 vector
  // normal dashpot: Fn = kn d - 2 zeta sqrt(meff kn) vn
  const ContactCoeffs cd = {5e6, 4e6, 0.5, 0.3, 0.0};
  double s3[3] = {0, 0, 0};
  const double vn[3] = {-0.1, 0, 0};
  linear_contact(n, 1e-4, vn, 2e-4, 1e-6, cd, s3, 1, 1, r);
  check_close("normal dashpot", r.fn, 500.0 + 2 * 0.3 * std::sqrt(2e-4 * 5e6) * 0.1, 1e-14);

  // --- mixing
  ContactCoeffs a1 = {5e6, 5e6, 0.5, 0.1, 0.1}, a2 = {5e6, 5e6, 0.0, 0.4, 0.0};
  ContactCoeffs mx = mix_coeffs(a1, a2);
  check_close("equal stiffness mixes to itself", mx.kn, 5e6, 1e-15);
  check_close("friction takes the minimum", mx.mu, 0.0, 0.0);
  check_close("damping ratio geometric mean", mx.zn, 0.2, 1e-15);
  check_close("series rule", mix_series(1e6, 3e6), 2 * 3e12 / 4e6, 1e-15);

  // --- local damping: F - alpha |F| sign(v)
  check_close("damping, v > 0", local_damping(10.0, 1.0, 0.7), 3.0, 1e-15);
  check_close("damping, v < 0", local_damping(10.0, -1.0, 0.7), 17.0, 1e-15);
  check_close("damping, F < 0, v > 0", local_damping(-10.0, 1.0, 0.7), -17.0, 1e-15);
  check_close("damping, v = 0", local_damping(10.0, 0.0, 0.7), 10.0, 0.0);

  // damped Verlet stability: the 1-DOF map of fix nve/clump (kick with the force damped by
  // the sign of the half-step velocity, drift) on k = m = 1 grows beyond
  // omega dt = 2 / sqrt(1 + alpha) and decays below it; bisection of the threshold
  for (double alpha : {0.1, 0.3, 0.7, 0.9}) {
    auto grows = [alpha](double wdt) {
      double x = 1.0, v = 0.0;
      for (int n = 0; n < 4000; n++) {
        const double f = -x;
        v += wdt * local_damping(f, v, alpha);
        x += wdt * v;
        if (!(std::fabs(x) < 1.0e3)) return true;
      }
      return false;
    };
    double lo = 1.0, hi = 2.0;
    for (int it = 0; it < 40; it++) {
      const double mid = 0.5 * (lo + hi);
      (grows(mid) ? hi : lo) = mid;
    }
    check_close("damped Verlet limit omega dt = 2/sqrt(1+alpha)", lo, 2.0 * damped_step_factor(alpha), 1e-3);
    if (grows(0.98 * 2.0 * damped_step_factor(alpha)) || !grows(1.02 * 2.0 * damped_step_factor(alpha)))
      check_close("damped Verlet: stable 2 % below, unstable 2 % above the limit", 1.0, 0.0, 0.0);
  }
  check_close("damped step factor, alpha 0", damped_step_factor(0.0), 1.0, 1e-15);

  // --- Wendland C2 kernel (eq. 18): normalisation, gradient, compact support
  for (int dim : {2, 3}) {
    WendlandC2 k;
    const double hk = 1.7e-3;
    ++checks;
    if (!k.set(hk, dim)) { ++failures; std::printf("FAIL kernel set\n"); }
    // integral over the support: 3d 4 pi Int r^2 W dr, 2d 2 pi Int r W dr (Simpson, 2e5 cells)
    const int n = 200000;
    const double dr = 2.0 * hk / n;
    double integral = 0.0;
    for (int i = 0; i <= n; i++) {
      const double r = i * dr;
      const double wgt = (i == 0 || i == n) ? 1.0 : ((i % 2) ? 4.0 : 2.0);
      integral += wgt * (dim == 3 ? 4.0 * PI * r * r : 2.0 * PI * r) * k.w(r);
    }
    integral *= dr / 3.0;
    check_close(dim == 3 ? "kernel integral 3d" : "kernel integral 2d", integral, 1.0, 1e-6);
    check_close("kernel zero at 2h", k.w(2.0 * hk), 0.0, 0.0, 0.0);
    check_close("kernel zero beyond 2h", k.w(2.5 * hk), 0.0, 0.0, 0.0);
    check_close("gradient zero beyond 2h", k.dwdr(2.1 * hk), 0.0, 0.0, 0.0);
    // dW/dr against a central difference, and w_and_grad against w and dwdr
    for (double q : {0.1, 0.7, 1.3, 1.9}) {
      const double r = q * hk, e = 1e-9;
      const double fd = (k.w(r + e) - k.w(r - e)) / (2 * e);
      check_close("dW/dr vs finite difference", k.dwdr(r), fd, 1e-6);
      double wv, fdw;
      k.w_and_grad(r, wv, fdw);
      check_close("w_and_grad value", wv, k.w(r), 1e-14);
      check_close("w_and_grad gradient", fdw * r, k.dwdr(r), 1e-12);
    }
    // gradient vector dx * fdw against finite differences of W(|x|) at x and at -x:
    // grad W(x) = -grad W(-x) (antisymmetry used for action-reaction in the pair styles)
    const double dx[3] = {0.4e-3, -0.3e-3, 0.9e-3};
    const double r = std::sqrt(dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]);
    double wv, fdw;
    k.w_and_grad(r, wv, fdw);
    auto wat = [&](double x0, double x1, double x2) {
      return k.w(std::sqrt(x0 * x0 + x1 * x1 + x2 * x2));
    };
    const double e = 1e-9;
    for (int sgn : {1, -1})
      for (int d = 0; d < 3; d++) {
        double p[3] = {sgn * dx[0], sgn * dx[1], sgn * dx[2]}, q[3] = {p[0], p[1], p[2]};
        p[d] += e;
        q[d] -= e;
        const double fd = (wat(p[0], p[1], p[2]) - wat(q[0], q[1], q[2])) / (2 * e);
        check_close("gradient vector (antisymmetric in x)", sgn * dx[d] * fdw, fd, 1e-6);
      }
  }
  {
    WendlandC2 k;
    ++checks;
    if (k.set(-1.0, 3) || k.set(1.0, 4)) { ++failures; std::printf("FAIL kernel accepts bad h or dim\n"); }
  }

  // ---- drag law (demsph_drag.h): Ergun / Wen-Yu in the Gidaspow form of Sun et al. 2013
  {
    const double mu = 1e-3, rho = 1000.0, d = 2e-3, PIv = 3.14159265358979323846;
    const double V = PIv / 6 * d * d * d;
    // Stokes limit, eps = 1, Re -> 0: V coef = 3 pi mu d
    DragResult r = drag_law(1.0, 0.0, d, mu, rho);
    check_close("Wen-Yu Stokes limit 3 pi mu d", V * r.coef, 3 * PIv * mu * d, 1e-9);
    // single sphere at Re = 10 (eps = 1): F = Cd (pi d^2/4) rho w^2 / 2, Cd = 24/Re (1 + 0.15 Re^0.687)
    const double w10 = 10 * mu / (rho * d);
    r = drag_law(1.0, w10, d, mu, rho);
    const double cd = 24.0 / 10 * (1 + 0.15 * std::pow(10.0, 0.687));
    check_close("Wen-Yu Re=10 standard drag", V * r.coef * w10, cd * PIv * d * d / 4 * rho * w10 * w10 / 2, 1e-12);
    check_close("Re", r.re, 10.0, 1e-12);
    // Wen-Yu at eps = 0.9, Re = 2000: Cd = 0.44, beta = 0.75 Cd eps (1-eps) rho w eps^-2.65 / d
    {
      const double eps = 0.9, w = 2000 * mu / (eps * rho * d);
      r = drag_law(eps, w, d, mu, rho);
      const double beta = 0.75 * 0.44 * eps * (1 - eps) * rho * w * std::pow(eps, -2.65) / d;
      check_close("Wen-Yu Re>1000 beta/(1-eps)", r.coef, beta / (1 - eps), 1e-12);
    }
    // Ergun at eps = 0.45: beta = 150 (1-eps)^2 mu/(eps d^2) + 1.75 (1-eps) rho w/d
    {
      const double eps = 0.45, w = 0.01;
      r = drag_law(eps, w, d, mu, rho);
      const double beta = 150 * (1 - eps) * (1 - eps) * mu / (eps * d * d) + 1.75 * (1 - eps) * rho * w / d;
      check_close("Ergun beta/(1-eps)", r.coef, beta / (1 - eps), 1e-12);
      // fixed bed: the drag per unit bed volume (1-eps)/V * V coef w at w = U/eps equals
      // eps times Ergun's -dp/dx (the fluid's share of the pressure gradient)
      const double U = eps * w;
      check_close("Ergun bed drag = eps * Ergun dp/dx", (1 - eps) * r.coef * w,
                  eps * ergun_pressure_gradient(eps, U, d, mu, rho), 1e-12);
      // slope = d(coef w)/dw by finite difference
      const double h = 1e-7;
      const double fd = (drag_law(eps, w + h, d, mu, rho).coef * (w + h) -
                         drag_law(eps, w - h, d, mu, rho).coef * (w - h)) / (2 * h);
      check_close("Ergun slope", r.slope, fd, 1e-7);
      const double w2 = 0.05;
      const double fd2 = (drag_law(0.9, w2 + h, d, mu, rho).coef * (w2 + h) -
                          drag_law(0.9, w2 - h, d, mu, rho).coef * (w2 - h)) / (2 * h);
      check_close("Wen-Yu slope", drag_law(0.9, w2, d, mu, rho).slope, fd2, 1e-6);
    }
    // the jump at eps = 0.8 in the Stokes limit: Ergun / Wen-Yu = 37.5 / (18 0.8^-2.65) = 1.154
    {
      const double e = drag_law(0.8, 0.0, d, mu, rho).coef;
      const double y = drag_law(0.8 + 1e-12, 0.0, d, mu, rho).coef;
      check_close("sharp switch ratio", e / y, 37.5 / (18 * std::pow(0.8, -2.65)), 1e-9);
      // smooth transition: continuous at 0.8 (midway), the pure laws 0.05 away (within 2.5 %)
      const double m = drag_law(0.8, 0.0, d, mu, rho, DRAG_SMOOTH).coef;
      check_close("smooth midway", m, 0.5 * (e + y), 1e-9);
      check_close("smooth -> Ergun", drag_law(0.75, 0.0, d, mu, rho, DRAG_SMOOTH).coef,
                  drag_law(0.75, 0.0, d, mu, rho).coef, 0.025);
      check_close("smooth -> Wen-Yu", drag_law(0.85, 0.0, d, mu, rho, DRAG_SMOOTH).coef,
                  drag_law(0.85, 0.0, d, mu, rho).coef, 0.025);
    }
  }

  // ---- platen servo (demsph_servo.h), closed loop on a plant that is NOT the servo's model.
  // The plant is a specimen under the top platen whose true stiffness K = r * Nc kn differs
  // from the servo's estimate Nc kn (r != 1: the skeleton is softer or stiffer than the sum
  // of the platen contacts) and whose top creeps at vc: per step the stress changes by
  //   sigma_{n+1} = sigma_n - K (v_n - vc) dt / A,   v_n = servo(sigma_n)
  // (v > 0 lifts the top platen and must unload the specimen).  The tests below are about the
  // loop's behaviour, measured by iterating it, against the closed form of a linear
  // first-order recursion e_{n+1} = (1 - alpha r) e_n: a servo with the wrong sign, a gain
  // off by a factor or a feed-forward with the wrong sign fails them.
  {
    const double A = 4.9e-4, kn = 5e6, dt = 2e-6, P = 5e4, vmax = 10.0;
    const int nc = 17;
    // iterate the plant n steps from sigma0; returns the last error, the error ratio of the
    // last two steps in *rate and the largest |error| in *emax
    auto loop = [&](double r, double alpha, double vc, double vfollow, int n, double *rate,
                    double *emax) {
      double sigma = 3.1e4, eprev = sigma - P, e = eprev;
      *emax = std::fabs(e);
      for (int k = 0; k < n; k++) {
        const double v = platen_servo_velocity(sigma, P, A, kn, nc, dt, alpha, vmax, vfollow);
        sigma -= r * nc * kn * (v - vc) * dt / A;
        eprev = e;
        e = sigma - P;
        if (std::fabs(e) > *emax) *emax = std::fabs(e);
      }
      *rate = (eprev != 0.0) ? e / eprev : 0.0;
      return e;
    };
    double rate, emax;
    // convergence with a mismatched plant: measured contraction per step = 1 - alpha r
    for (double r : {0.4, 1.0, 1.7})
      for (double alpha : {0.25, 0.5}) {
        const double e = loop(r, alpha, 0.0, 0.0, 4, &rate, &emax);
        check_close("servo closed loop: contraction per step = 1 - alpha r", rate, 1.0 - alpha * r, 1e-9);
        check_close("servo closed loop: error after 4 steps", e, std::pow(1 - alpha * r, 4) * (3.1e4 - P), 1e-9);
        ++checks;
        if (std::fabs(loop(r, alpha, 0.0, 0.0, 200, &rate, &emax)) > 1e-6 * P) {
          ++failures;
          std::printf("FAIL servo does not settle at P (r %g alpha %g)\n", r, alpha);
        }
      }
    // stability threshold of the loop: alpha r < 2 settles (an overshooting oscillation that
    // decays), alpha r > 2 grows without bound (until the velocity cap)
    {
      const double es = loop(1.9 / 0.5, 0.5, 0.0, 0.0, 400, &rate, &emax);
      ++checks;
      if (!(std::fabs(es) < 1e-6 * P && rate < 0.0)) {
        ++failures;
        std::printf("FAIL servo alpha r = 1.9 should settle by damped oscillation: e %g rate %g\n", es, rate);
      }
      const double eu = loop(2.1 / 0.5, 0.5, 0.0, 0.0, 60, &rate, &emax);
      ++checks;
      if (!(std::fabs(eu) > 10 * 1.9e4 && rate < -1.0)) {
        ++failures;
        std::printf("FAIL servo alpha r = 2.1 should diverge: e %g rate %g\n", eu, rate);
      }
    }
    // a creeping specimen (top moving down at 1.2 mm/s): with the creep speed fed forward the
    // stress settles at P exactly; without, it settles at the fixed point e = vc / G of the
    // recursion, G = alpha A / (Nc kn dt) (the platen must move at vc: v = G e = vc), below P
    {
      const double vc = -1.2e-3, alpha = 0.5;
      check_close("servo with feed-forward of the creep settles at P",
                  loop(1.0, alpha, vc, vc, 200, &rate, &emax), 0.0, 0.0, 1e-9 * P);
      const double G = alpha * A / (nc * kn * dt);
      const double e = loop(1.0, alpha, vc, 0.0, 200, &rate, &emax);
      check_close("servo without feed-forward: steady error vc / G", e, vc / G, 1e-9);
      ++checks;
      if (!(e < -0.01 * P)) { ++failures; std::printf("FAIL creep error should be a visible deficit: %g\n", e); }
    }
    // saturation and no contact (sign conventions: approach = downward = negative)
    check_close("servo cap", platen_servo_velocity(3.1e4, P, A, kn, nc, dt, 0.5, 1e-3), -1e-3, 1e-15);
    check_close("servo without contact approaches", platen_servo_velocity(0.0, P, A, kn, 0, dt, 0.5, 0.05), -0.05, 1e-15);
    check_close("servo above target retreats", platen_servo_velocity(2 * P, P, A, kn, 0, dt, 0.5, 0.05), 0.05, 1e-15);
  }

  // --- membrane laws (demsph_membrane.h) on an undeformed cylinder grid: ncol nodes per
  // ring at radius rc, nrow rows from z = 0 to z = H (closed forms of the polygonal prism)
  {
    const int ncol = 45, nrow = 28;
    const double rc = 12.935e-3, H = 48e-3, rm = 0.435e-3, dz = H / (nrow - 1);
    auto X = [&](int r, int c, double *x) {
      c = ((c % ncol) + ncol) % ncol;
      const double th = 2.0 * PI * c / ncol;
      x[0] = rc * std::cos(th);
      x[1] = rc * std::sin(th);
      x[2] = r * dz;
    };
    double vol = 0.0, alat = 0.0, atop = 0.0, asum = 0.0, ring = 0.0, axial = 0.0, maxdev = 0.0;
    const double bot[3] = {0.0, 0.0, 0.0}, top[3] = {0.0, 0.0, H};
    for (int r = 0; r < nrow; r++)
      for (int c = 0; c < ncol; c++) {
        double p[3], xl[3], xr[3], xd[3], xu[3], pd[3], tt[3], N[3];
        X(r, c, p);
        X(r, c - 1, xl);
        X(r, c + 1, xr);
        X(r > 0 ? r - 1 : r, c, xd);
        X(r < nrow - 1 ? r + 1 : r, c, xu);
        const double nl = membrane_normal(xl, xr, xd, xu, tt, N);
        asum += membrane_area(nl);
        // the normal of a regular grid is radial
        for (int d = 0; d < 2; d++) maxdev = std::fmax(maxdev, std::fabs(N[d] / nl - p[d] / rc));
        maxdev = std::fmax(maxdev, std::fabs(N[2] / nl));
        if (r > 0 && r < nrow - 1 && c == 3)
          check_close("interior tributary area rc sin(2 pi / n) dz", membrane_area(nl),
                      rc * std::sin(2 * PI / ncol) * dz, 1e-12);
        ring += std::sqrt((xr[0] - p[0]) * (xr[0] - p[0]) + (xr[1] - p[1]) * (xr[1] - p[1]));
        if (r + 1 < nrow) {
          X(r + 1, c + 1, pd);
          axial += dz;
          membrane_cell(p, xr, pd, xu, vol, alat);
        }
        if (r == nrow - 1) atop += membrane_top_fan(top, p, xr, vol);
        if (r == 0) membrane_bottom_fan(bot, p, xr, vol);
      }
    check_close("regular grid normal = radial unit vector", maxdev, 0.0, 0.0, 1e-14);
    const double prism = 0.5 * ncol * rc * rc * std::sin(2 * PI / ncol) * H;
    const double lateral = ncol * 2.0 * rc * std::sin(PI / ncol) * H;
    check_close("volume of the grid = polygonal prism", vol, prism, 1e-12);
    check_close("lateral area of the grid = polygon perimeter x H", alat, lateral, 1e-12);
    check_close("top cross-section = polygon area", atop, 0.5 * ncol * rc * rc * std::sin(2 * PI / ncol), 1e-12);
    // the tributary areas (normal from the neighbours two columns apart, half cells at the
    // end rows) sum to the lateral area times cos(pi / n) (-> the lateral area as n grows)
    check_close("tributary areas sum = lateral area cos(pi/n)", asum, lateral * std::cos(PI / ncol), 1e-12);
    check_close("inner-face volume V_c - r_m A", vol - rm * alat,
                0.5 * ncol * rc * rc * std::sin(2 * PI / ncol) * H - rm * lateral, 1e-12);
    check_close("ring spacing = chord", membrane_ring_spacing(ring / nrow, ncol), 2 * rc * std::sin(PI / ncol), 1e-12);
    check_close("axial rest length (1 - t) dz", membrane_axial_rest(axial / (nrow - 1), ncol, 0.1) * ncol,
                0.9 * dz * ncol, 1e-12);
    check_close("inner fraction (r - r_m) / r", membrane_inner_fraction(rc, rm), (rc - rm) / rc, 1e-15);
    check_close("inner fraction inside r_m", membrane_inner_fraction(0.5 * rm, rm), 0.0, 0.0, 0.0);
    // spring: k (L - l0) along d
    const double xi[3] = {0.0, 0.0, 0.0}, xj[3] = {3.0, 4.0, 0.0};
    double f[3] = {0.0, 0.0, 0.0};
    membrane_spring(xi, xj, 2.0, 4.0, f);
    check_close("spring force x", f[0], 2.0 * (5.0 - 4.0) * 0.6, 1e-15);
    check_close("spring force y", f[1], 2.0 * (5.0 - 4.0) * 0.8, 1e-15);
    double g[3] = {0.0, 0.0, 0.0};
    membrane_spring(xi, xj, 2.0, 6.0, g);
    check_close("compressed spring pushes apart", g[0], -2.0 * 0.6, 1e-15);
  }

  // --- membrane backstop (demsph_membrane.h): a sphere against the triangle a = (0,0,0),
  // b = (0,1,0), c = (0,0,1) of the plane x = 0 (normal (b - a) x (c - a) = +x: outward)
  {
    const double a[3] = {0.0, 0.0, 0.0}, b[3] = {0.0, 1.0, 0.0}, c[3] = {0.0, 0.0, 1.0};
    double n[3], lam[3];
    // centre inside (s = -0.3), R 0.5, rm 0.1: delta = -0.3 + 0.5 - 0.1 = 0.1
    const double p1[3] = {-0.3, 0.25, 0.25};
    check_close("backstop delta = s + R - rm", membrane_backstop(p1, 0.5, 0.1, a, b, c, n, lam), 0.1, 1e-14);
    check_close("backstop normal outward", n[0], 1.0, 1e-15);
    check_close("backstop weights (1 - u - v, u, v)", lam[0], 0.5, 1e-14);
    check_close("backstop weight u", lam[1], 0.25, 1e-14);
    check_close("backstop weight v", lam[2], 0.25, 1e-14);
    // short of the outer face (s = -0.45: delta < 0), centre through (s > 0), outside the
    // triangle's projection: nothing
    const double p2[3] = {-0.45, 0.25, 0.25}, p3[3] = {0.05, 0.25, 0.25}, p4[3] = {-0.3, 0.8, 0.8};
    check_close("backstop short of the outer face", membrane_backstop(p2, 0.5, 0.1, a, b, c, n, lam), 0.0, 0.0, 0.0);
    check_close("backstop centre through: escaped, left alone", membrane_backstop(p3, 0.5, 0.1, a, b, c, n, lam), 0.0, 0.0, 0.0);
    check_close("backstop outside the triangle", membrane_backstop(p4, 0.5, 0.1, a, b, c, n, lam), 0.0, 0.0, 0.0);
    // the regular Table-3 cell: a 4.5 mm sphere in contact with the four nodes (0.87 mm, at
    // 1.8 mm) sits 2.37 mm inside the node plane and 0.55 mm short of the outer face
    const double s0 = 1.8e-3, rm = 0.435e-3, R = 2.25e-3;
    const double dcen = std::sqrt((R + rm) * (R + rm) - 0.5 * s0 * s0);
    const double q0[3] = {0.0, 0.0, 0.0}, q1[3] = {0.0, s0, 0.0}, q2[3] = {0.0, s0, s0}, p5[3] = {-dcen, 0.6 * s0, 0.3 * s0};
    check_close("backstop: ordinary contact holds nothing", membrane_backstop(p5, R, rm, q0, q1, q2, n, lam), 0.0, 0.0, 0.0);
  }

  // --- corrected pressure gradient (demsph_interp.h): exact for a linear field on a
  // disordered, one-sided (wall-truncated) neighbourhood, blind to a uniform pressure;
  // the uncorrected difference form is not exact there
  {
    WendlandC2 k;
    k.set(1.0e-3, 3);
    std::mt19937 gen(7);
    std::uniform_real_distribution<double> u(-2.0e-3, 2.0e-3);
    for (int side = 0; side < 2; side++) {
      CorrectedGradient cg, cg_back;
      int n = 0;
      while (n < 60) {
        double r[3] = {u(gen), u(gen), u(gen)};    // r = x_j - x_i
        if (side && r[2] > 0.0) continue;          // neighbours i only above: a wall below j
        const double rr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (rr >= 2.0e-3 || rr == 0.0) continue;
        double w, fdw;
        k.w_and_grad(rr, w, fdw);
        // p_i - p_j for p = p0 - 9810 z + 50 x: -grad p . r
        const double df = -(50.0 * r[0] - 9810.0 * r[2]);
        const double vi = interp_volume(1.0e-9 * (1.0 + 0.3 * u(gen) / 2.0e-3), 1.0);
        cg.add(vi, r, fdw, df);
        cg_back.add(vi, r, fdw, df);    // + a uniform pressure: cancels in p_i - p_j
        n++;
      }
      double g[3], gb[3];
      check_close("corrected gradient solvable", cg.solve(g) ? 1.0 : 0.0, 1.0, 0.0);
      cg_back.solve(gb);
      check_close("corrected gradient z", g[2], -9810.0, 1e-10);
      check_close("corrected gradient x", g[0], 50.0, 1e-9);
      check_close("corrected gradient y", g[1], 0.0, 0.0, 1e-7);
      check_close("uncorrected sum is not exact here (scene check)",
                  std::fabs(cg.b[2] / -9810.0 - 1.0) > 1e-3 ? 1.0 : 0.0, 1.0, 0.0);
    }
    // coplanar neighbours: singular, the uncorrected sum
    CorrectedGradient flat;
    for (int i = 1; i < 10; i++) {
      const double r[3] = {1.0e-4 * i, 2.0e-4 * (i % 3), 0.0};
      flat.add(1.0, r, -1.0, 2.0);
    }
    double g[3];
    check_close("coplanar gradient is singular", flat.solve(g) ? 1.0 : 0.0, 0.0, 0.0);
    check_close("singular: the plain sum", g[0], flat.b[0], 1e-15);
    check_close("interp volume m/rhobar", interp_volume(2.0e-6, 500.0), 4.0e-9, 1e-15);
    // porosity normalized: a grain at a plane wall (half its kernel in the fluid) gives its
    // volume to the fluid with twice the kernel weights; below a quarter support at most 4;
    // no fluid at all: not counted
    check_close("grain share bulk", grain_share(1.0), 1.0, 1e-15);
    check_close("grain share half support", grain_share(0.5), 2.0, 1e-15);
    check_close("grain share clamp", grain_share(0.1), 1.0 / ASHARE_MIN, 1e-15);
    check_close("grain share no fluid", grain_share(0.0), 0.0, 0.0);
    // wall image: a boundary particle of lattice volume dx^3 next to fluid of number density
    // 1 / dx^3 weighs 1; the fluid next to it compressed by 1e-3 gives its image 1e-3 more;
    // its solid is the packing's next to it (porosity 0.47: 0.53)
    const double dx3 = 2.99e-3 * 2.99e-3 * 2.99e-3;
    check_close("wall image weight at rest", wall_image_weight(dx3, 1.0 / dx3), 1.0, 1e-15);
    check_close("wall image weight compressed", wall_image_weight(dx3, 1.0 / (dx3 * (1.0 - 1e-3))),
                1.0 / (1.0 - 1e-3), 1e-15);
    check_close("wall image solid", wall_image_solid(0.47), 0.53, 1e-15);
  }


  // ---- undrained servo (demsph_undrained.h), closed loop on plants that are NOT its model.
  // (1) Quasi-static skeleton of true stiffness Kt = Ke / r that answers fully within the step:
  //   e_{n+1} = e_n + (u_{n+1} - u_n - dsig_n) / Kt + n (u_{n+1} - u_n) / Kf,
  // with dsig a step of the cell pressure at step 0.  (2) A skeleton with inertia: its volume
  // strain x is a damped oscillator of angular frequency w, damping ratio zeta, driven by the
  // effective stress, x'' + 2 zeta w x' + w^2 (x - (u - dsig)/K) = 0 (symplectic Euler, the
  // DEM step dt).  Both iterate the law and compare with the stability limits of the header.
  {
    const double Ke = 2.0e7, dsig = 1.0e4;
    // (1) quasi-static: returns the last error, *rate the last error ratio, *u the final u
    auto qs = [&](double r, double alpha, double beta, int n, double poro, double kf, double *rate, double *u) {
      const double kt = Ke / r;    // r = assumed / true stiffness
      const double cf = (kf > 0.0) ? poro / kf : 0.0;
      double uu = 0.0, e = 0.0, eprev = 0.0, eold = 0.0;
      // the cell pressure step: the skeleton swells by -dsig / Kt before the servo acts
      e = -dsig / kt;
      for (int k = 0; k < n; k++) {
        const double du = undrained_du(e, eprev, Ke, alpha, beta, 0.0, poro, kf);
        uu += du;
        eold = e;
        eprev = undrained_error_after(e, du, poro, kf);    // after the update of u
        e += du / kt + cf * du;
      }
      *rate = (eold != 0.0) ? e / eold : 0.0;
      *u = uu;
      return e;
    };
    double rate, u;
    for (double r : {0.5, 1.0, 1.6})
      for (double alpha : {0.3, 0.9}) {
        qs(r, alpha, 0.0, 5, 0.0, 0.0, &rate, &u);
        check_close("undrained quasi-static: contraction per step = 1 - alpha r", rate, 1.0 - alpha * r, 1e-9);
        const double e = qs(r, alpha, 0.0, 300, 0.0, 0.0, &rate, &u);
        check_close("undrained quasi-static settles (incompressible: B = 1)", u, dsig, 1e-9);
        check_close("undrained quasi-static: volume error gone", e, 0.0, 0.0, 1e-12);
      }
    // stability limit alpha r < 2 (beta = 0) and r (alpha + 2 beta) < 2 (with beta)
    for (auto ab : {std::make_pair(0.5, 0.0), std::make_pair(0.4, 0.3)}) {
      const double beta = ab.second, lim = 2.0 - 2.0 * beta;    // r = 1: alpha < 2 - 2 beta
      for (double f : {0.95, 1.05}) {
        const double alpha = f * lim;
        const double e = qs(1.0, alpha, beta, 2000, 0.0, 0.0, &rate, &u);
        const bool stable = std::fabs(e) < 1e-9 * dsig / Ke && std::fabs(u - dsig) < 1e-6 * dsig;
        ++checks;
        if (stable != (f < 1.0) || stable != undrained_quasistatic_stable(alpha, beta, 1.0)) {
          ++failures;
          std::printf("FAIL undrained quasi-static limit (alpha %g beta %g): e %g u %g\n", alpha, beta, e, u);
        }
      }
    }
    // finite Kf: Skempton B = 1 / (1 + n K / Kf) with K the TRUE skeleton stiffness
    for (double kf : {2.0e6, 2.0e7, 1.0e8})
      for (double beta : {0.0, 0.3}) {
        const double poro = 0.38, r = 0.7;
        const double e = qs(r, 0.5, beta, 4000, poro, kf, &rate, &u);
        check_close("undrained Skempton B with a finite Kf", u / dsig, 1.0 / (1.0 + poro * (Ke / r) / kf), 1e-9);
        check_close("undrained finite Kf: error gone", e, 0.0, 0.0, 1e-12);
      }
    check_close("target volume incompressible", undrained_target_volume(2.0, 5.0, 1.0, 0.4, 0.0), 2.0, 0.0);
    check_close("target volume Kf", undrained_target_volume(2.0, 5.0, 1.0, 0.4, 100.0), 2.0 * (1 - 0.4 * 4 / 100.0), 1e-15);
    check_close("rate limit", undrained_du(1.0, 0.0, 1e6, 1.0, 0.0, 10.0), -10.0, 1e-15);
    check_close("rate limit (other sign)", undrained_du(-1.0, 0.0, 1e6, 1.0, 0.0, 10.0), 10.0, 1e-15);
    check_close("sign: a swollen specimen lowers u", undrained_du(1e-4, 1e-4, 1e6, 0.5, 0.0, 0.0), -50.0, 1e-12);

    // (2) inertial skeleton: integral law alone, limit alpha < 2 zeta w dt
    const double dt = 2e-6, w = 2.0 * PI / (200 * dt), zeta = 0.2, lim = 2.0 * zeta * w * dt;
    auto dyn = [&](double alpha, int n, double *emax_late) {
      double x = -dsig / Ke, xv = 0.0, uu = 0.0, xprev = x;    // start at the drained answer
      *emax_late = 0.0;
      for (int k = 0; k < n; k++) {
        uu += undrained_du(x, xprev, Ke, alpha, 0.0, 0.0);
        xprev = x;
        xv += dt * (-2.0 * zeta * w * xv - w * w * (x - (uu - dsig) / Ke));
        x += dt * xv;
        if (k > n - 2000) *emax_late = std::max(*emax_late, std::fabs(x));
      }
      return uu;
    };
    double el;
    const double us = dyn(0.7 * lim, 40000, &el);
    check_close("undrained inertial plant below the limit settles: u", us, dsig, 1e-6);
    check_close("undrained inertial plant below the limit settles: e", el, 0.0, 0.0, 1e-9 * dsig / Ke);
    dyn(1.4 * lim, 40000, &el);
    ++checks;
    if (!(el > dsig / Ke)) {
      ++failures;
      std::printf("FAIL undrained inertial plant above the limit should diverge: late |e| %g\n", el);
    }
    // finite Kf on the inertial plant: the target moves with u at once (cf = n/Kf), the
    // skeleton slowly.  Gains beta 5, alpha 0.3 lim (stable for the incompressible fluid:
    // the proportional part's limit here is about 2 zeta / (w dt) = 12.7), n K/Kf = 0.25:
    // with eprev after the update the law settles at B = 1/(1 + n K/Kf); with eprev before
    // it, the proportional term acts on the target's instantaneous shift with the loop gain
    // K cf 2 beta = 2.5 > 2 and diverges
    auto dynkf = [&](double cf, bool after, int n, double *elate) {
      double x = -dsig / Ke, xv = 0.0, uu = 0.0, eprev = 0.0;
      *elate = 0.0;
      for (int k = 0; k < n; k++) {
        const double e = x + cf * uu;
        const double du = undrained_du(e, eprev, Ke, 0.3 * lim, 5.0, 0.0, cf, 1.0);
        uu += du;
        eprev = after ? undrained_error_after(e, du, cf, 1.0) : e;
        xv += dt * (-2.0 * zeta * w * xv - w * w * (x - (uu - dsig) / Ke));
        x += dt * xv;
        if (k > n - 2000) *elate = std::max(*elate, std::fabs(x + cf * uu));
        if (!std::isfinite(x) || std::fabs(x) > 1e3) { *elate = 1e3; break; }
      }
      return uu;
    };
    {
      const double cf = 0.25 / Ke;
      const double ui = dynkf(cf, true, 60000, &el);
      check_close("undrained inertial plant, finite Kf: B", ui / dsig, 1.0 / 1.25, 1e-6);
      dynkf(cf, false, 60000, &el);
      ++checks;
      if (!(el > dsig / Ke)) {
        ++failures;
        std::printf("FAIL undrained finite Kf, error before the update should diverge: late |e| %g\n", el);
      }
      dynkf(0.0, true, 60000, &el);
      check_close("undrained inertial plant beta 5 incompressible settles", el, 0.0, 0.0, 1e-9 * dsig / Ke);
    }
    std::printf("undrained servo: inertial limit 2 zeta w dt = %.5g\n", lim);
  }

  std::printf("%d passed, %d failed\n", checks - failures, failures);
  return failures ? 1 : 0;
}
