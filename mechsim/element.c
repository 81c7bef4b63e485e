/* element.c - quad / hex zone kernels with B-bar (see element.h). */
#include "mechsim/element.h"
#include "common/status.h"

#include <math.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

int ms_elem_npz(const ms_elem_kind *k) { return k->dim == 2 ? 4 : 8; }
int ms_elem_ngp(const ms_elem_kind *k) { return k->dim == 2 ? 4 : 8; }
int ms_elem_ndof(const ms_elem_kind *k) { return k->dim == 2 ? 8 : 24; }

/* Natural coordinates of the nodes in VTK order. */
static const double QN[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
static const double HN[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

static int bmat_quad(const ms_elem_kind *k, const double *xe, double *B, double *w, double *gpx,
                     double *Nout)
{
    const double g = 1.0 / sqrt(3.0);
    int ip = 0;
    for (int gj = 0; gj < 2; gj++)
        for (int gi = 0; gi < 2; gi++, ip++) {
            double xi = (gi ? g : -g), eta = (gj ? g : -g);
            double N[4], dxi[4], deta[4];
            for (int a = 0; a < 4; a++) {
                N[a] = 0.25 * (1 + QN[a][0] * xi) * (1 + QN[a][1] * eta);
                dxi[a] = 0.25 * QN[a][0] * (1 + QN[a][1] * eta);
                deta[a] = 0.25 * QN[a][1] * (1 + QN[a][0] * xi);
            }
            double j11 = 0, j12 = 0, j21 = 0, j22 = 0, r = 0, z = 0;
            for (int a = 0; a < 4; a++) {
                double x = xe[3 * a + 0], zz = xe[3 * a + 2];
                j11 += dxi[a] * x;  j12 += dxi[a] * zz;   /* dx/dxi, dz/dxi */
                j21 += deta[a] * x; j22 += deta[a] * zz;  /* dx/deta, dz/deta */
                r += N[a] * x; z += N[a] * zz;
            }
            double det = j11 * j22 - j12 * j21;
            if (!(det > 0.0))
                CM_FAIL(CM_ERR_INPUT, "zone with non-positive Jacobian (%g) at Gauss point %d", det, ip);
            if (k->axi && !(r > 0.0))
                CM_FAIL(CM_ERR_INPUT, "axisymmetric zone with r = %g <= 0 at a Gauss point", r);
            double *b = B ? B + (size_t)ip * 6 * 8 : NULL;
            if (b) memset(b, 0, sizeof(double) * 6 * 8);
            for (int a = 0; a < 4 && b; a++) {
                double dx = (j22 * dxi[a] - j12 * deta[a]) / det;
                double dz = (-j21 * dxi[a] + j11 * deta[a]) / det;
                b[0 * 8 + 2 * a + 0] = dx;
                if (k->axi) b[1 * 8 + 2 * a + 0] = N[a] / r;
                b[2 * 8 + 2 * a + 1] = dz;
                b[5 * 8 + 2 * a + 0] = dz;
                b[5 * 8 + 2 * a + 1] = dx;
            }
            w[ip] = det * (k->axi ? 2.0 * PI * r : k->thickness_m);
            if (gpx) { gpx[3 * ip] = r; gpx[3 * ip + 1] = 0.0; gpx[3 * ip + 2] = z; }
            if (Nout) for (int a = 0; a < 4; a++) Nout[4 * ip + a] = N[a];
        }
    return CM_OK;
}

static int bmat_hex(const double *xe, double *B, double *w, double *gpx, double *Nout)
{
    const double g = 1.0 / sqrt(3.0);
    int ip = 0;
    for (int gk = 0; gk < 2; gk++)
        for (int gj = 0; gj < 2; gj++)
            for (int gi = 0; gi < 2; gi++, ip++) {
                double p[3] = {gi ? g : -g, gj ? g : -g, gk ? g : -g};
                double N[8], dN[8][3], J[3][3] = {{0}}, X[3] = {0};
                for (int a = 0; a < 8; a++) {
                    double f[3];
                    for (int d = 0; d < 3; d++) f[d] = 1 + HN[a][d] * p[d];
                    N[a] = 0.125 * f[0] * f[1] * f[2];
                    dN[a][0] = 0.125 * HN[a][0] * f[1] * f[2];
                    dN[a][1] = 0.125 * HN[a][1] * f[0] * f[2];
                    dN[a][2] = 0.125 * HN[a][2] * f[0] * f[1];
                    for (int i = 0; i < 3; i++) {
                        X[i] += N[a] * xe[3 * a + i];
                        for (int j = 0; j < 3; j++) J[i][j] += dN[a][i] * xe[3 * a + j]; /* dx_j/dxi_i */
                    }
                }
                double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1])
                           - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0])
                           + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
                if (!(det > 0.0))
                    CM_FAIL(CM_ERR_INPUT, "zone with non-positive Jacobian (%g) at Gauss point %d", det, ip);
                w[ip] = det;
                if (gpx) for (int i = 0; i < 3; i++) gpx[3 * ip + i] = X[i];
                if (Nout) for (int a = 0; a < 8; a++) Nout[8 * ip + a] = N[a];
                if (!B) continue;   /* the weights only (ms_elem_weights) */
                double Ji[3][3];
                Ji[0][0] = (J[1][1] * J[2][2] - J[1][2] * J[2][1]) / det;
                Ji[0][1] = (J[0][2] * J[2][1] - J[0][1] * J[2][2]) / det;
                Ji[0][2] = (J[0][1] * J[1][2] - J[0][2] * J[1][1]) / det;
                Ji[1][0] = (J[1][2] * J[2][0] - J[1][0] * J[2][2]) / det;
                Ji[1][1] = (J[0][0] * J[2][2] - J[0][2] * J[2][0]) / det;
                Ji[1][2] = (J[0][2] * J[1][0] - J[0][0] * J[1][2]) / det;
                Ji[2][0] = (J[1][0] * J[2][1] - J[1][1] * J[2][0]) / det;
                Ji[2][1] = (J[0][1] * J[2][0] - J[0][0] * J[2][1]) / det;
                Ji[2][2] = (J[0][0] * J[1][1] - J[0][1] * J[1][0]) / det;
                double *b = B + (size_t)ip * 6 * 24;
                memset(b, 0, sizeof(double) * 6 * 24);
                for (int a = 0; a < 8; a++) {
                    double gx[3]; /* dN/dx_j = sum_i Jinv[j][i] dN/dxi_i */
                    for (int j = 0; j < 3; j++)
                        gx[j] = Ji[j][0] * dN[a][0] + Ji[j][1] * dN[a][1] + Ji[j][2] * dN[a][2];
                    int c = 3 * a;
                    b[0 * 24 + c + 0] = gx[0];
                    b[1 * 24 + c + 1] = gx[1];
                    b[2 * 24 + c + 2] = gx[2];
                    b[3 * 24 + c + 0] = gx[1]; b[3 * 24 + c + 1] = gx[0];   /* xy */
                    b[4 * 24 + c + 1] = gx[2]; b[4 * 24 + c + 2] = gx[1];   /* yz */
                    b[5 * 24 + c + 2] = gx[0]; b[5 * 24 + c + 0] = gx[2];   /* zx */
                }
            }
    return CM_OK;
}

int ms_elem_bmat(const ms_elem_kind *k, const double *xe, double *B, double *w, double *vol_m3,
                 double *gpx, double *N)
{
    int ngp = ms_elem_ngp(k), nd = ms_elem_ndof(k);
    CM_TRY(k->dim == 2 ? bmat_quad(k, xe, B, w, gpx, N) : bmat_hex(xe, B, w, gpx, N));
    double vol = 0.0;
    for (int ip = 0; ip < ngp; ip++) vol += w[ip];
    *vol_m3 = vol;
    if (!k->bbar) return CM_OK;
    /* b_bar = (1/V) sum_ip w b_ip ; B_bar = B + (1/3) m (b_bar - b) */
    double bbar[MS_MAX_EDOF] = {0};
    for (int ip = 0; ip < ngp; ip++) {
        const double *b = B + (size_t)ip * 6 * nd;
        for (int c = 0; c < nd; c++) bbar[c] += w[ip] * (b[c] + b[nd + c] + b[2 * nd + c]);
    }
    for (int c = 0; c < nd; c++) bbar[c] /= vol;
    for (int ip = 0; ip < ngp; ip++) {
        double *b = B + (size_t)ip * 6 * nd;
        for (int c = 0; c < nd; c++) {
            double corr = (bbar[c] - (b[c] + b[nd + c] + b[2 * nd + c])) / 3.0;
            b[c] += corr; b[nd + c] += corr; b[2 * nd + c] += corr;
        }
    }
    return CM_OK;
}

/* The Gauss weights det J of a hexahedron alone: bmat_hex's J and det term for term (the same
 * values, bit for bit), without the shape values, point coordinates and strain operators.
 * Zone averages call it for every zone (results, porosity, histories: 3-5 times a zone a
 * solve), where bmat_hex's general loops cost 11 000 instructions a call (callgrind, 20^3). */
static int weights_hex(const double *xe, double *w)
{
    const double g = 1.0 / sqrt(3.0);
    int ip = 0;
    for (int gk = 0; gk < 2; gk++)
        for (int gj = 0; gj < 2; gj++)
            for (int gi = 0; gi < 2; gi++, ip++) {
                double p0 = gi ? g : -g, p1 = gj ? g : -g, p2 = gk ? g : -g;
                double j00 = 0, j01 = 0, j02 = 0, j10 = 0, j11 = 0, j12 = 0, j20 = 0, j21 = 0, j22 = 0;
                for (int a = 0; a < 8; a++) {
                    double f0 = 1 + HN[a][0] * p0, f1 = 1 + HN[a][1] * p1, f2 = 1 + HN[a][2] * p2;
                    double d0 = 0.125 * HN[a][0] * f1 * f2, d1 = 0.125 * HN[a][1] * f0 * f2, d2 = 0.125 * HN[a][2] * f0 * f1;
                    const double *x = xe + 3 * a;
                    j00 += d0 * x[0]; j01 += d0 * x[1]; j02 += d0 * x[2];
                    j10 += d1 * x[0]; j11 += d1 * x[1]; j12 += d1 * x[2];
                    j20 += d2 * x[0]; j21 += d2 * x[1]; j22 += d2 * x[2];
                }
                double det = j00 * (j11 * j22 - j12 * j21) - j01 * (j10 * j22 - j12 * j20) + j02 * (j10 * j21 - j11 * j20);
                if (!(det > 0.0))
                    CM_FAIL(CM_ERR_INPUT, "zone with non-positive Jacobian (%g) at Gauss point %d", det, ip);
                w[ip] = det;
            }
    return CM_OK;
}

int ms_elem_weights(const ms_elem_kind *k, const double *xe, double *w, double *vol_m3)
{
    CM_TRY(k->dim == 2 ? bmat_quad(k, xe, NULL, w, NULL, NULL) : weights_hex(xe, w));
    double vol = 0.0;
    for (int ip = 0; ip < ms_elem_ngp(k); ip++) vol += w[ip];
    *vol_m3 = vol;
    return CM_OK;
}

void ms_elem_face_weights(const ms_elem_kind *k, int nf, const double *xf, double *wts)
{
    if (k->dim == 2) {
        double dx = xf[3] - xf[0], dz = xf[5] - xf[2];
        double L = sqrt(dx * dx + dz * dz);
        if (k->axi) {
            /* integral of N_a 2 pi r ds with r linear along the edge */
            double r1 = xf[0], r2 = xf[3];
            wts[0] = 2.0 * PI * L * (2.0 * r1 + r2) / 6.0;
            wts[1] = 2.0 * PI * L * (r1 + 2.0 * r2) / 6.0;
        } else {
            wts[0] = wts[1] = 0.5 * L * k->thickness_m;
        }
        return;
    }
    /* the bilinear face x(s, t) = sum N_a x_a: w_a = integral of N_a |x_s x x_t| ds dt */
    static const double S[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    const double g = 1.0 / sqrt(3.0);
    for (int a = 0; a < nf; a++) wts[a] = 0.0;
    for (int ip = 0; ip < 4; ip++) {
        double s = S[ip][0] * g, t = S[ip][1] * g, xs[3] = {0, 0, 0}, xt[3] = {0, 0, 0};
        for (int a = 0; a < 4; a++)
            for (int d = 0; d < 3; d++) {
                xs[d] += 0.25 * S[a][0] * (1 + S[a][1] * t) * xf[3 * a + d];
                xt[d] += 0.25 * S[a][1] * (1 + S[a][0] * s) * xf[3 * a + d];
            }
        double c0 = xs[1] * xt[2] - xs[2] * xt[1], c1 = xs[2] * xt[0] - xs[0] * xt[2], c2 = xs[0] * xt[1] - xs[1] * xt[0];
        double jac = sqrt(c0 * c0 + c1 * c1 + c2 * c2);
        for (int a = 0; a < 4; a++) wts[a] += 0.25 * (1 + S[a][0] * s) * (1 + S[a][1] * t) * jac;
    }
}

int ms_elem_face_node(const ms_elem_kind *k, int lf, int a)
{
    static const int QF[6][2] = {{0, 3}, {1, 2}, {0, 0}, {0, 0}, {0, 1}, {3, 2}};
    static const int HF[6][4] = {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};
    return k->dim == 2 ? QF[lf][a] : HF[lf][a];
}
