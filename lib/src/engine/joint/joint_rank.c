/* Conditioning of the joint path's loop-closure rows (joint_rank.h). */
#include "engine/joint/joint_rank.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kanesim/status.h"
#include "base/tuning.h"

/* Workspaces; ρ = 1 (well conditioned) until the first update. */
int ks_jrank_init(ks_jrank *R, int nc) {
  memset(R, 0, sizeof *R);
  R->nc = nc;
  R->rho_lam = ks_tuning_from_env().joint_rho_lam; /* experiments: 2.5e-3 */
  R->rho_min = 1;
  if (nc == 0) return 0;
  R->rho = malloc(sizeof(double) * (size_t)nc);
  R->L = malloc(sizeof(double) * (size_t)nc * (size_t)nc);
  if (!R->rho || !R->L) return KS_ERR_MEMORY;
  for (int k = 0; k < nc; k++) R->rho[k] = 1;
  return 0;
}

/* Ordered LDLᵀ of scale x S (right-looking, in row order): a pivot at or below
 * 1e-14 of its row's diagonal eliminates nothing (the row depends on the
 * earlier ones); ρ_k = pivot / s0_k, clamped to [0, 1]. */
void ks_jrank_update(ks_jrank *R, const double *S, double scale, const double *s0) {
  int n = R->nc;
  if (n == 0) return;
  double *A = R->L;
  memcpy(A, S, sizeof(double) * (size_t)n * (size_t)n);
  R->rho_min = 1;
  for (int k = 0; k < n; k++) {
    double *ck = A + (size_t)k * n, d = ck[k], diag = fabs(S[(size_t)k * n + k]);
    double s = s0[k] > 0 ? s0[k] : scale * diag;
    double r = s > 0 ? scale * d / s : 0;
    R->rho[k] = r < 0 ? 0 : r > 1 ? 1 : r;
    if (R->rho[k] < R->rho_min) R->rho_min = R->rho[k];
    if (!(d > 1e-14 * diag)) continue;
    for (int j = k + 1; j < n; j++) {
      double *cj = A + (size_t)j * n, l = ck[j] / d; /* symmetric: column k below the diagonal */
      if (l == 0) continue;
      for (int i = j; i < n; i++) cj[i] -= l * ck[i];
    }
  }
  R->checks++;
}

/* λ_k's weight factor. */
double ks_jrank_lam_weight(const ks_jrank *R, int k) {
  if (!R->rho || !(R->rho_lam > 0)) return 1;
  return R->rho[k] < R->rho_lam ? R->rho[k] / R->rho_lam : 1;
}

/* Free. */
void ks_jrank_free(ks_jrank *R) {
  free(R->rho);
  free(R->L);
  memset(R, 0, sizeof *R);
}
