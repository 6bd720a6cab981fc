/* Time a CasADi-generated function call by call, in C.
 *
 * Usage: time_generated LIB NAME INPUTS OUTPUTS TIMES
 *   LIB      the shared library built from generated/NAME.c
 *   NAME     the function's name (its C symbol)
 *   INPUTS   binary file of doubles: N rows, each the function's dense inputs one after another
 *   OUTPUTS  written: N rows of the dense outputs one after another
 *   TIMES    written: N doubles, the wall time of each call [ns] (CLOCK_MONOTONIC)
 *
 * Each call gets its own timing, so percentiles (p50, p99) are those of single calls. The
 * function's memory is checked out once, as a simulator would hold it, and each call writes
 * into one small output buffer (copied out after its time is taken).
 *
 * FEEDBACK=OUT_OFFSET:IN_OFFSET:LENGTH in the environment copies that part of each call's
 * outputs into the next row's inputs before the next call (a previous force fed back, as in
 * a simulation).
 */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef long long int casadi_int;
typedef int (*eval_t)(const double **, double **, casadi_int *, double *, int);
typedef int (*work_t)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
typedef casadi_int (*count_t)(void);
typedef const casadi_int *(*sparsity_t)(casadi_int);
typedef int (*checkout_t)(void);
typedef void (*incref_t)(void);

static void *symbol(void *lib, const char *name, const char *suffix) {
  char buf[256];
  snprintf(buf, sizeof buf, "%s%s", name, suffix);
  void *s = dlsym(lib, buf);
  if (!s) {
    fprintf(stderr, "time_generated: symbol %s missing\n", buf);
    exit(1);
  }
  return s;
}

static casadi_int numel(const casadi_int *sp) { return sp[0] * sp[1]; }

int main(int argc, char **argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: time_generated LIB NAME INPUTS OUTPUTS TIMES\n");
    return 2;
  }
  void *lib = dlopen(argv[1], RTLD_NOW);
  if (!lib) {
    fprintf(stderr, "time_generated: %s\n", dlerror());
    return 1;
  }
  const char *name = argv[2];
  eval_t eval = (eval_t)symbol(lib, name, "");
  work_t work = (work_t)symbol(lib, name, "_work");
  count_t n_in = (count_t)symbol(lib, name, "_n_in"), n_out = (count_t)symbol(lib, name, "_n_out");
  sparsity_t sp_in = (sparsity_t)symbol(lib, name, "_sparsity_in");
  sparsity_t sp_out = (sparsity_t)symbol(lib, name, "_sparsity_out");
  checkout_t checkout = (checkout_t)symbol(lib, name, "_checkout");
  incref_t incref = (incref_t)symbol(lib, name, "_incref");

  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  work(&sz_arg, &sz_res, &sz_iw, &sz_w);
  casadi_int ni = n_in(), no = n_out(), len_in = 0, len_out = 0;
  for (casadi_int i = 0; i < ni; ++i) len_in += numel(sp_in(i));
  for (casadi_int i = 0; i < no; ++i) len_out += numel(sp_out(i));

  FILE *fin = fopen(argv[3], "rb");
  if (!fin) { perror(argv[3]); return 1; }
  fseek(fin, 0, SEEK_END);
  long bytes = ftell(fin);
  fseek(fin, 0, SEEK_SET);
  long rows = bytes / (long)(sizeof(double) * len_in);
  double *in = malloc(sizeof(double) * len_in * rows), *out = malloc(sizeof(double) * len_out * rows);
  double *times = malloc(sizeof(double) * rows);
  /* Each call writes into one small buffer, copied to its row after the call's time is
   * taken: writing straight into a large array put a page's first touch (about 1.5 us on this
   * machine, even after a memset) into every seventh call's time of the voyage's step. */
  double *scratch = malloc(sizeof(double) * (len_out + 1));
  if (fread(in, sizeof(double), len_in * rows, fin) != (size_t)(len_in * rows)) return 1;
  fclose(fin);

  const double **arg = malloc(sizeof(double *) * (sz_arg > ni ? sz_arg : ni));
  double **res = malloc(sizeof(double *) * (sz_res > no ? sz_res : no));
  casadi_int *iw = malloc(sizeof(casadi_int) * (sz_iw + 1));
  double *w = malloc(sizeof(double) * (sz_w + 1));
  long fb_out = -1, fb_in = 0, fb_len = 0;
  const char *fb = getenv("FEEDBACK");
  if (fb && sscanf(fb, "%ld:%ld:%ld", &fb_out, &fb_in, &fb_len) != 3) {
    fprintf(stderr, "time_generated: FEEDBACK must be OUT_OFFSET:IN_OFFSET:LENGTH\n");
    return 2;
  }
  incref();
  int mem = checkout();
  for (long k = 0; k < rows; ++k) {
    if (fb_out >= 0 && k > 0)
      for (long j = 0; j < fb_len; ++j) in[k * len_in + fb_in + j] = out[(k - 1) * len_out + fb_out + j];
    casadi_int off = 0;
    for (casadi_int i = 0; i < ni; ++i) { arg[i] = in + k * len_in + off; off += numel(sp_in(i)); }
    off = 0;
    for (casadi_int i = 0; i < no; ++i) { res[i] = scratch + off; off += numel(sp_out(i)); }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int flag = eval(arg, res, iw, w, mem);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (flag) { fprintf(stderr, "time_generated: call %ld returned %d\n", k, flag); return 1; }
    times[k] = (t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec);
    memcpy(out + k * len_out, scratch, sizeof(double) * len_out);
  }
  FILE *fo = fopen(argv[4], "wb"), *ft = fopen(argv[5], "wb");
  if (!fo || !ft) { perror("output"); return 1; }
  fwrite(out, sizeof(double), len_out * rows, fo);
  fwrite(times, sizeof(double), rows, ft);
  fclose(fo);
  fclose(ft);
  return 0;
}
