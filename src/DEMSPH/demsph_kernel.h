/* -*- c++ -*- ----------------------------------------------------------
   DEMSPH package for LAMMPS: coupled DEM-SPH for saturated sand.
   Wendland C2 kernel (Khalili et al. 2024, eq. 18; Wendland 1995), one object with the
   prefactors set once, used by every DEMSPH style that needs a kernel.

     W(r, h) = alpha_d (1 - q/2)^4 (2 q + 1),  q = r/h < 2, 0 beyond (support radius 2h)
     alpha_3 = 21 / (16 pi h^3),  alpha_2 = 7 / (4 pi h^2)
     dW/dr   = -5 alpha_d q (1 - q/2)^3 / h
------------------------------------------------------------------------- */

#ifndef LMP_DEMSPH_KERNEL_H
#define LMP_DEMSPH_KERNEL_H

#include <cmath>

namespace LAMMPS_NS {
namespace DEMSPH {

  struct WendlandC2 {
    double h = 0.0, inv_h = 0.0, cut = 0.0, cutsq = 0.0, alpha = 0.0;
    int dim = 3;

    // set smoothing length and dimension (2 or 3); returns false for bad arguments
    bool set(double h_, int dim_)
    {
      if (!(h_ > 0.0) || (dim_ != 2 && dim_ != 3)) return false;
      h = h_;
      dim = dim_;
      inv_h = 1.0 / h;
      cut = 2.0 * h;
      cutsq = cut * cut;
      const double pi = 3.14159265358979323846;
      alpha = (dim == 3) ? 21.0 / (16.0 * pi * h * h * h) : 7.0 / (4.0 * pi * h * h);
      return true;
    }

    double w(double r) const
    {
      const double q = r * inv_h;
      if (q >= 2.0) return 0.0;
      const double t = 1.0 - 0.5 * q;
      const double t2 = t * t;
      return alpha * t2 * t2 * (2.0 * q + 1.0);
    }

    // dW/dr (<= 0)
    double dwdr(double r) const
    {
      const double q = r * inv_h;
      if (q >= 2.0) return 0.0;
      const double t = 1.0 - 0.5 * q;
      return -5.0 * alpha * q * t * t * t * inv_h;
    }

    // W and (1/r) dW/dr together (the gradient is dx * fdw); fdw is finite at r = 0
    void w_and_grad(double r, double &wv, double &fdw) const
    {
      const double q = r * inv_h;
      if (q >= 2.0) {
        wv = fdw = 0.0;
        return;
      }
      const double t = 1.0 - 0.5 * q;
      const double t3 = t * t * t;
      wv = alpha * t3 * t * (2.0 * q + 1.0);
      fdw = -5.0 * alpha * t3 * inv_h * inv_h;
    }
  };

}    // namespace DEMSPH
}    // namespace LAMMPS_NS

#endif
