"""The C source of :mod:`wits.rover.c_loop` (the small-angle solver as a plain C loop).

Kept as a string so that it ships inside the package. Each function follows
its numba counterpart (``terrain/sampling.py``, ``rover/kernels.py``,
``rover/small_angle.py``) operation for operation, float32 differences of
grid values included, so the two agree to rounding of the math library.
"""

SOURCE = r"""
#include <math.h>

#define G_WX0 0
#define G_WX1 1
#define G_WX2 2
#define G_WY0 3
#define G_WY1 4
#define G_WY2 5
#define G_WZ 6
#define G_BX 7
#define G_BZ 8
#define G_RADIUS 9
#define G_YEFF 10
#define G_RLEN 11
#define G_C0 12
#define G_S0 13
#define G_W0 14
#define G_W1 15
#define G_W2 16
#define G_CARRIES 17

static const double DEG = 180.0 / 3.14159265358979323846;

static double bilinear(const float *z, long nr, long nc, double x0, double y0, double dx, double dy,
                       double x, double y) {
    double fj = (x - x0) * (1.0 / dx) - 0.5;
    double fi = (y0 - y) * (1.0 / dy) - 0.5;
    if (fj > 0.0 && fi > 0.0 && fj < (double)(nc - 1) && fi < (double)(nr - 1)) {
        long j0 = (long)fj, i0 = (long)fi;
        double tj = fj - j0, ti = fi - i0;
        const float *p = z + i0 * nc + j0;
        float a = p[0], b = p[1], c = p[nc], d = p[nc + 1];
        double top = a + tj * (float)(b - a);
        double bot = c + tj * (float)(d - c);
        double v = top + ti * (bot - top);
        if (v == v) return v;
    }
    /* the careful path: clamp to the centre lattice, skip zero weights */
    if (!(fj >= -0.5 && fj <= nc - 0.5 && fi >= -0.5 && fi <= nr - 0.5)) return NAN;
    if (fj < 0.0) fj = 0.0; else if (fj > nc - 1) fj = nc - 1.0;
    if (fi < 0.0) fi = 0.0; else if (fi > nr - 1) fi = nr - 1.0;
    long im = nr - 2 > 0 ? nr - 2 : 0, jm = nc - 2 > 0 ? nc - 2 : 0;
    long i0 = (long)fi < im ? (long)fi : im, j0 = (long)fj < jm ? (long)fj : jm;
    double ti = fi - i0, tj = fj - j0;
    long i1 = i0 + 1 < nr ? i0 + 1 : i0, j1 = j0 + 1 < nc ? j0 + 1 : j0;
    double v = 0.0, w;
    w = (1.0 - ti) * (1.0 - tj); if (w > 0.0) v += w * z[i0 * nc + j0];
    w = (1.0 - ti) * tj;         if (w > 0.0) v += w * z[i0 * nc + j1];
    w = ti * (1.0 - tj);         if (w > 0.0) v += w * z[i1 * nc + j0];
    w = ti * tj;                 if (w > 0.0) v += w * z[i1 * nc + j1];
    return v;
}

static double nearest(const float *z, long nr, long nc, double x0, double y0, double dx, double dy,
                      double x, double y) {
    double fj = (x - x0) * (1.0 / dx);
    double fi = (y0 - y) * (1.0 / dy);
    if (fj >= 0.0 && fi >= 0.0 && fj < nc && fi < nr) return z[(long)fi * nc + (long)fj];
    return NAN;
}

/* One side's chain; returns 0 when a link would have to stretch. */
static int side_chain(double h_front, double h_mid, double h_rear, const double *G,
                      double *dphi, double *th, double *zr, double *sd_out, double *cd_out) {
    double bx = G[G_BX], bz = G[G_BZ], wz = G[G_WZ], r_len = G[G_RLEN], c0 = G[G_C0], s0 = G[G_S0];
    double xa, xb, xw, ha, hb, hw;
    if (G[G_CARRIES] == 0.0) { xa = G[G_WX1]; xb = G[G_WX2]; xw = G[G_WX0]; ha = h_mid; hb = h_rear; hw = h_front; }
    else { xa = G[G_WX0]; xb = G[G_WX1]; xw = G[G_WX2]; ha = h_front; hb = h_mid; hw = h_rear; }
    double dx = xa - xb, dz = ha - hb;
    if (fabs(dz) >= dx) return 0;
    double inv = 1.0 / sqrt(dx * dx + dz * dz);
    double zb = ha + (bx - xa) * dz * inv + (bz - wz) * dx * inv;
    double xf, zf, zf_nom, za;
    if (G[G_CARRIES] == 0.0) { xf = xw; zf = hw; zf_nom = wz; za = zb; }
    else { xf = bx; zf = zb; zf_nom = bz; za = hw; }
    double ez = zf - za;
    if (fabs(ez) >= r_len) return 0;
    double sp = ez / r_len;
    double cp = sqrt(1.0 - sp * sp);
    double sd = sp * c0 - cp * s0, cd = cp * c0 + sp * s0;
    *zr = zf - xf * sd - zf_nom * cd;
    *dphi = atan2(sd, cd);
    *th = atan2(dz, dx);
    *sd_out = sd;
    *cd_out = cd;
    return 1;
}

void solve_small_angle_c(const float *z, const float *zmax, const float *relief, long nr, long nc,
                         double x0, double y0, double dx, double dy,
                         const double *xs, const double *ys, const double *heading, long n,
                         const double *G, const double *bxs, const double *bys, long nb, double bzb,
                         const double *limits, double *out, double *wheel_z, unsigned char *flags) {
    double last = NAN, sh = 0.0, ch = 0.0;
    double wx[6] = {G[G_WX0], G[G_WX1], G[G_WX2], G[G_WX0], G[G_WX1], G[G_WX2]};
    double wy[6] = {G[G_WY0], G[G_WY1], G[G_WY2], -G[G_WY0], -G[G_WY1], -G[G_WY2]};
    for (long k = 0; k < n; k++) {
        double px = xs[k], py = ys[k];
        if (heading[k] != last) { last = heading[k]; sh = sin(last); ch = cos(last); }
        double h[6], cx[6], cy[6];
        int bad = 0;
        for (int w = 0; w < 6; w++) {
            cx[w] = px + wx[w] * sh - wy[w] * ch;
            cy[w] = py + wx[w] * ch + wy[w] * sh;
            h[w] = bilinear(z, nr, nc, x0, y0, dx, dy, cx[w], cy[w]) + G[G_RADIUS];
            if (!(h[w] == h[w])) bad = 1;
        }
        int flag = 0;
        double lever = 2.0 * G[G_YEFF], lift = 0.0, c1 = 0.0;
        double dphi_l, th_l, zr_l, sl, cl, dphi_r, th_r, zr_r, sr_, cr_;
        if (bad) flag = 1;
        else {
            double d = G[G_W0] * (h[0] - h[3]) + G[G_W1] * (h[1] - h[4]) + G[G_W2] * (h[2] - h[5]);
            double inv = 1.0 / sqrt(d * d + lever * lever);
            lift = d * inv; c1 = lever * inv;
            int ok_l = side_chain(h[0] - G[G_WY0] * lift, h[1] - G[G_WY1] * lift, h[2] - G[G_WY2] * lift, G,
                                  &dphi_l, &th_l, &zr_l, &sl, &cl);
            int ok_r = side_chain(h[3] + G[G_WY0] * lift, h[4] + G[G_WY1] * lift, h[5] + G[G_WY2] * lift, G,
                                  &dphi_r, &th_r, &zr_r, &sr_, &cr_);
            if (!(ok_l && ok_r)) flag = 2;
        }
        if (flag) {
            flags[k] = (unsigned char)flag;
            for (int i = 0; i < 9; i++) out[i * n + k] = NAN;
            for (int w = 0; w < 6; w++) wheel_z[k * 6 + w] = NAN;
            continue;
        }
        for (int w = 0; w < 6; w++) wheel_z[k * 6 + w] = h[w];
        double d2 = zr_l - zr_r;
        double inv = 1.0 / sqrt(d2 * d2 + lever * lever);
        double s2 = d2 * inv, c2 = lever * inv;
        double sr = lift * c2 + c1 * s2, cr = c1 * c2 - lift * s2;
        double c_sum = cl * cr_ - sl * sr_, s_sum = sl * cr_ + cl * sr_;
        double t = 0.5 * (1.0 + c_sum);
        double cp = sqrt(t > 0.0 ? t : 0.0);
        double sp = cp > 0.0 ? s_sum / (2.0 * cp) : 1.0;
        double zc = 0.5 * (zr_l + zr_r), pitch = 0.5 * (dphi_l + dphi_r), roll = atan2(sr, cr);
        double rocker = 0.5 * (dphi_l - dphi_r), bl = th_l - dphi_l, br = th_r - dphi_r;
        /* R = Rz(90 deg - heading) . Ry(-pitch) . Rx(roll): the rows used below */
        double R2 = sh * (-sp * cr) - ch * (-sr), R5 = ch * (-sp * cr) + sh * (-sr);
        double R6 = sp, R7 = cp * sr, R8 = cp * cr;
        double tilt = atan2(sqrt(R2 * R2 + R5 * R5), R8);
        double clear = INFINITY;
        for (long m = 0; m < nb; m++) {
            double b0 = bxs[m], b1 = bys[m];
            double qx = px + b0 * sh - b1 * ch, qy = py + b0 * ch + b1 * sh;
            double qz = zc + R6 * b0 + R7 * b1 + R8 * bzb;
            double g = nearest(zmax, nr, nc, x0, y0, dx, dy, qx, qy);
            if (qz - g < clear) clear = qz - g;
        }
        if (clear == INFINITY) clear = NAN;
        double step = 0.0;
        for (int w = 0; w < 6; w++) {
            double s = nearest(relief, nr, nc, x0, y0, dx, dy, cx[w], cy[w]);
            if (s > step) step = s;
        }
        int f = 0;
        if (tilt > limits[0]) f |= 4;
        if (fabs(rocker) > limits[1]) f |= 8;
        if (fabs(bl) > limits[2] || fabs(br) > limits[2]) f |= 16;
        if (clear < limits[3]) f |= 32;
        if (step > limits[4]) f |= 64;
        flags[k] = (unsigned char)f;
        out[0 * n + k] = zc;
        out[1 * n + k] = pitch * DEG;
        out[2 * n + k] = roll * DEG;
        out[3 * n + k] = tilt * DEG;
        out[4 * n + k] = rocker * DEG;
        out[5 * n + k] = bl * DEG;
        out[6 * n + k] = br * DEG;
        out[7 * n + k] = clear;
        out[8 * n + k] = step;
    }
}
"""
