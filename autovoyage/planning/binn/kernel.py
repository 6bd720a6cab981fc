"""The BINN update step as a fused C kernel: explicit Euler on eq. 6.1 in log-activity form.

The numpy step of :class:`~autovoyage.planning.binn.dynamics.ShuntingNetwork` evaluates, per
cell and per step, a log-sum-exp over the 8 neighbours (8 exponentials and a logarithm) and a
log-add-exp (one more of each): about 11 transcendental functions per cell. This kernel runs
the *same* Euler scheme (``x+ = a x + b P`` with ``a = 1 - dt (A + P)``, ``b = dt B``,
eq. 6.1-6.4, the step checked against the same positivity and stability bounds) with one
logarithm per cell, by scaling each column j (a row of cells across the leg, at one station
along it) with its own reference ``R_j = max_i z_ij``:

    y_ij = exp(z_ij - R_j)                    in (0, 1], the activity relative to its column
    s_ij = sum_k w_k y_nb(k) exp(R_nb - R_j)  the neighbour sum P_ij / exp(R_j)
    q_ij = a_ij y_ij + dt B s_ij              x+_ij / exp(R_j)
    z+_ij = R_j + log q_ij,   R+_j = max_i z+_ij,   y+_ij = q_ij exp(R_j - R+_j)

so the exponentials are per column (3 per column and step), the logarithm per cell, and no
activity is ever held linearly across columns: ``z`` (the log activity) stays the state, and
the scheme keeps the log form's freedom from underflow. Where the scaling could lose digits
the kernel falls back, cell by cell, to the exact log-sum-exp of the numpy step: at target
cells (their input E), in a column without activity yet (the front of the priming) or whose
neighbour column's reference differs by more than ``DEEP`` (600) in log, and next to a cell
whose activity lies more than ``DEEP`` below its column's reference (behind a wall). The two
steps agree to rounding (tested to 1e-12 relative on random landscapes).

The C source is kept in this module (so it ships with the package) and built on first use
into the library cache by :func:`autovoyage.codegen.build.build_library`, with the project's
strict flags (``-std=c99 -pedantic -Wall -Wextra -Werror``).
"""

from __future__ import annotations

import ctypes
import hashlib
from functools import cache

import numpy as np

from autovoyage.codegen.build import build_library, cache_dir
from autovoyage.types import FloatArray

__all__ = ["SOURCE", "kernel_step"]

#: C source of ``binn_step`` (see the module docstring).
SOURCE = r"""
/* BINN shunting equation (eq. 6.1), explicit Euler in log-activity form, fused kernel.
 * Written by autovoyage/planning/binn/kernel.py; see its docstring. Grid (n x m) row-major,
 * i across (rows), j along (columns). kind: 0 free, 1 obstacle, 2 target. open: bit k set
 * when direction k of DIRECTIONS is a neighbour (inside the grid, weight > 0, no corner cut).
 */
#include <math.h>
#include <string.h>

#define DEEP 600.0
#define FLOOR (-60.0)

static const int DI[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
static const int DJ[8] = {-1, 0, 1, -1, 1, -1, 0, 1};

static double logaddexp(double x, double y) {
    double hi = x > y ? x : y, lo = x > y ? y : x;
    if (hi == -INFINITY) return -INFINITY;
    if (lo - hi < FLOOR) return hi;
    return hi + log1p(exp(lo - hi));
}

static double flush_exp(double t) { return t < FLOOR ? 0.0 : exp(t); }

int binn_step(int n, int m, int steps, double *z, double *xo, const unsigned char *kind,
              const unsigned char *open, const double *lw, const double *par, double *work,
              unsigned char *flags) {
    const double A = par[0], B = par[1], D = par[2], E = par[3], dt = par[4];
    const double log_e = log(E), log_dtb = log(dt * B), y_deep = exp(-DEEP);
    const int mp2 = m + 2;
    const size_t nm = (size_t)n * m, npad = (size_t)(n + 2) * mp2;
    double *y = work;               /* (n+2) x (m+2), zero border: x / exp(R_j) */
    double *q = y + npad;           /* n x m: x+ / exp(R_j) (fast cells), z+ (exact cells) */
    double *zd = q + nm;            /* n x m: z of the deep cells */
    double *R = zd + nm;            /* m: column references */
    double *eR = R + m, *cfm = eR + m, *cfp = cfm + m, *qmax = cfp + m, *zmax = qmax + m;
    unsigned char *deep = flags;    /* (n+2) x (m+2), zero border */
    unsigned char *ex = deep + npad;             /* n x m: cell took the exact path */
    unsigned char *colx = ex + nm;               /* m: column takes the exact path */
    double w[8];
    int i, j, k, s, ndeep = 0;
    for (k = 0; k < 8; ++k) w[k] = lw[k] == -INFINITY ? 0.0 : exp(lw[k]);
    memset(y, 0, sizeof(double) * npad);
    memset(deep, 0, npad);
    /* references and scaled activity from z */
    for (j = 0; j < m; ++j) R[j] = -INFINITY;
    for (i = 0; i < n; ++i)
        for (j = 0; j < m; ++j)
            if (z[i * m + j] > R[j]) R[j] = z[i * m + j];
    for (i = 0; i < n; ++i)
        for (j = 0; j < m; ++j) {
            const size_t c = (size_t)i * m + j, p = (size_t)(i + 1) * mp2 + j + 1;
            if (z[c] == -INFINITY) continue;
            if (z[c] - R[j] < -DEEP) { deep[p] = 1; zd[c] = z[c]; ++ndeep; }
            else y[p] = exp(z[c] - R[j]);
        }
    for (s = 0; s < steps; ++s) {
        for (j = 0; j < m; ++j) {
            colx[j] = R[j] == -INFINITY;
            eR[j] = exp(R[j]);
            cfm[j] = cfp[j] = 0.0;
            qmax[j] = 0.0;
            zmax[j] = -INFINITY;
            if (colx[j]) continue;
            if (j > 0 && R[j - 1] > -INFINITY) {
                double d = R[j - 1] - R[j];
                if (d > DEEP || d < -DEEP) colx[j] = 1; else cfm[j] = exp(d);
            }
            if (j < m - 1 && R[j + 1] > -INFINITY) {
                double d = R[j + 1] - R[j];
                if (d > DEEP || d < -DEEP) colx[j] = 1; else cfp[j] = exp(d);
            }
        }
        for (i = 0; i < n; ++i) {
            for (j = 0; j < m; ++j) {
                const size_t c = (size_t)i * m + j, p = (size_t)(i + 1) * mp2 + j + 1;
                const unsigned char kc = kind[c], oc = open[c];
                /* the target (input E), a column without activity or with a steep neighbour
                 * column, a free cell not reached yet (the front), deep cells and their
                 * neighbours take the exact path */
                int exact = kc == 2 || colx[j] || (kc == 0 && y[p] == 0.0);
                if (!exact && ndeep) {
                    exact = deep[p];
                    for (k = 0; k < 8 && !exact; ++k)
                        exact = (oc >> k & 1) && deep[p + DI[k] * mp2 + DJ[k]];
                }
                ex[c] = (unsigned char)exact;
                if (exact) {
                    /* the numpy step's log-sum-exp over the neighbours, on z */
                    double t[8], top = -INFINITY, tot = 0.0, log_s, S, a, zc, zz;
                    for (k = 0; k < 8; ++k) {
                        const size_t pn = p + DI[k] * mp2 + DJ[k];
                        const int jj = j + DJ[k];
                        t[k] = -INFINITY;
                        if (!(oc >> k & 1)) continue;
                        if (deep[pn]) t[k] = zd[(size_t)(i + DI[k]) * m + jj] + lw[k];
                        else if (y[pn] > 0.0) t[k] = R[jj] + log(y[pn]) + lw[k];
                        if (t[k] > top) top = t[k];
                    }
                    if (top > -INFINITY) {
                        for (k = 0; k < 8; ++k)
                            if (t[k] - top >= FLOOR) tot += exp(t[k] - top);
                        log_s = top + log(tot);
                    } else {
                        log_s = -INFINITY;
                    }
                    S = flush_exp(log_s);
                    if (kc == 1) {
                        double x = xo[c];
                        xo[c] = x + dt * (-A * x + (B - x) * S - (D + x) * E);
                        q[c] = -INFINITY;
                        continue;
                    }
                    a = 1.0 - dt * (A + S);
                    if (kc == 2) { log_s = logaddexp(log_s, log_e); a -= dt * E; }
                    zc = deep[p] ? zd[c] : (y[p] > 0.0 ? R[j] + log(y[p]) : -INFINITY);
                    zc += a > 0.0 ? log(a) : -INFINITY;
                    zz = logaddexp(zc, log_dtb + log_s);
                    q[c] = zz;
                    if (zz > zmax[j]) zmax[j] = zz;
                    continue;
                }
                {
                    const double *yp = y + p;
                    double sm, s0, sp, sum, S, a, qq;
                    if (oc == 0xFF) {
                        sm = w[0] * yp[-mp2 - 1] + w[3] * yp[-1] + w[5] * yp[mp2 - 1];
                        s0 = w[1] * yp[-mp2] + w[6] * yp[mp2];
                        sp = w[2] * yp[-mp2 + 1] + w[4] * yp[1] + w[7] * yp[mp2 + 1];
                    } else {
                        sm = ((oc & 1) ? w[0] * yp[-mp2 - 1] : 0.0)
                           + ((oc & 8) ? w[3] * yp[-1] : 0.0)
                           + ((oc & 32) ? w[5] * yp[mp2 - 1] : 0.0);
                        s0 = ((oc & 2) ? w[1] * yp[-mp2] : 0.0)
                           + ((oc & 64) ? w[6] * yp[mp2] : 0.0);
                        sp = ((oc & 4) ? w[2] * yp[-mp2 + 1] : 0.0)
                           + ((oc & 16) ? w[4] * yp[1] : 0.0)
                           + ((oc & 128) ? w[7] * yp[mp2 + 1] : 0.0);
                    }
                    sum = cfm[j] * sm + s0 + cfp[j] * sp;
                    S = sum * eR[j];
                    if (kc == 1) {
                        double x = xo[c];
                        xo[c] = x + dt * (-A * x + (B - x) * S - (D + x) * E);
                        q[c] = 0.0;
                        continue;
                    }
                    a = 1.0 - dt * (A + S);
                    qq = (a > 0.0 ? a : 0.0) * yp[0] + dt * B * sum;
                    q[c] = qq;
                    if (qq > qmax[j]) qmax[j] = qq;
                }
            }
        }
        /* new references R+_j, scaled activity and deep cells */
        for (j = 0; j < m; ++j) {
            double r = qmax[j] > 0.0 ? R[j] + log(qmax[j]) : -INFINITY;
            r = r > zmax[j] ? r : zmax[j];
            cfp[j] = qmax[j] > 0.0 ? exp(R[j] - r) : 0.0;
            cfm[j] = R[j]; /* old reference, for the deep cells' logarithm */
            R[j] = r;
        }
        ndeep = 0;
        for (i = 0; i < n; ++i)
            for (j = 0; j < m; ++j) {
                const size_t c = (size_t)i * m + j, p = (size_t)(i + 1) * mp2 + j + 1;
                double yy;
                deep[p] = 0;
                if (ex[c]) {
                    double zz = q[c];
                    y[p] = 0.0;
                    if (zz == -INFINITY) continue;
                    if (zz - R[j] < -DEEP) { deep[p] = 1; zd[c] = zz; ++ndeep; }
                    else y[p] = exp(zz - R[j]);
                    continue;
                }
                yy = q[c] * cfp[j];
                if (yy >= y_deep || yy == 0.0) { y[p] = yy; continue; }
                deep[p] = 1; zd[c] = cfm[j] + log(q[c]); y[p] = 0.0; ++ndeep;
            }
    }
    for (i = 0; i < n; ++i)
        for (j = 0; j < m; ++j) {
            const size_t c = (size_t)i * m + j, p = (size_t)(i + 1) * mp2 + j + 1;
            if (kind[c] == 1) z[c] = -INFINITY;
            else if (deep[p]) z[c] = zd[c];
            else z[c] = y[p] > 0.0 ? R[j] + log(y[p]) : -INFINITY;
        }
    return 0;
}
"""

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)
_UCHAR_P = ctypes.POINTER(ctypes.c_ubyte)


@cache
def _library() -> ctypes.CDLL:
    """Build (once, cached by content hash) and load the kernel."""
    digest = hashlib.sha256(SOURCE.encode()).hexdigest()[:16]
    src_dir = cache_dir() / "sources" / f"binn_step-{digest}"
    src_dir.mkdir(parents=True, exist_ok=True)
    src = src_dir / "binn_step.c"
    if not src.is_file() or src.read_text() != SOURCE:
        tmp = src_dir / f"binn_step.c.{np.random.default_rng().integers(1 << 62)}"
        tmp.write_text(SOURCE)
        tmp.replace(src)  # atomic: a concurrent build never reads half a file
    lib = ctypes.CDLL(str(build_library("binn_step", src_dir)))
    fn = lib.binn_step
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, _DOUBLE_P, _DOUBLE_P, _UCHAR_P,
                   _UCHAR_P, _DOUBLE_P, _DOUBLE_P, _DOUBLE_P, _UCHAR_P]  # fmt: skip
    return lib


class KernelBuffers:
    """Work arrays of :func:`kernel_step` for one grid shape, allocated once.

    Parameters
    ----------
    shape : (int, int)
        Grid (n_across, n_along).
    """

    def __init__(self, shape: tuple[int, int]) -> None:
        n, m = shape
        self.shape = (n, m)
        self.work = np.zeros((n + 2) * (m + 2) + 2 * n * m + 6 * m)
        self.flags = np.zeros((n + 2) * (m + 2) + n * m + m, dtype=np.uint8)


def _ptr(a: np.ndarray, kind: type) -> ctypes._Pointer:
    return a.ctypes.data_as(ctypes.POINTER(kind))


def kernel_step(z: FloatArray, x_obstacle: FloatArray, kind: np.ndarray, open_mask: np.ndarray,
                log_w: FloatArray, params: FloatArray, steps: int,
                buffers: KernelBuffers) -> None:  # fmt: skip
    """Advance ``steps`` Euler steps of eq. 6.1 in place, in the fused C kernel.

    Parameters
    ----------
    z : ndarray, shape (n, m), float64, C-contiguous
        Log activity of the free cells (-inf: no activity; obstacle cells -inf); updated.
    x_obstacle : ndarray, shape (n, m), float64, C-contiguous
        Linear activity of the obstacle cells, in [-D, 0]; updated where ``kind == 1``.
    kind : ndarray, shape (n, m), uint8
        0 free, 1 obstacle (input -E), 2 target (input +E), eq. 6.2.
    open_mask : ndarray, shape (n, m), uint8
        Bit k set where direction k of
        :data:`~autovoyage.planning.binn.neighbours.DIRECTIONS` is a neighbour of the cell.
    log_w : ndarray, shape (8,)
        log w_k = log(mu / d_k) per direction (eq. 6.4), -inf for no weight.
    params : ndarray, shape (5,)
        A [1/s], B, D, E [1/s], dt [s]; dt already checked against the bounds.
    steps : int
        Number of Euler steps, each of dt seconds.
    buffers : KernelBuffers
        Work arrays for this shape.
    """
    n, m = z.shape
    _library().binn_step(n, m, int(steps), _ptr(z, ctypes.c_double),
                         _ptr(x_obstacle, ctypes.c_double), _ptr(kind, ctypes.c_ubyte),
                         _ptr(open_mask, ctypes.c_ubyte), _ptr(log_w, ctypes.c_double),
                         _ptr(params, ctypes.c_double), _ptr(buffers.work, ctypes.c_double),
                         _ptr(buffers.flags, ctypes.c_ubyte))  # fmt: skip
