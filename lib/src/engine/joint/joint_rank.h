/* Conditioning of the joint path's loop-closure rows near singular
 * configurations (issue #5). A row of a loop block that becomes dependent on
 * the others while the mechanism moves (gen fourbars: the x-row of each cut
 * joint when every bar is horizontal) keeps a tree-coordinate Jacobian row of
 * the size θ of the distance to the singularity. Measure: the ordered LDLᵀ of
 * the Schur complement S = J_c M⁻¹ J_cᵀ (rows in their order, no pivoting),
 * each row's remaining pivot d_k over its free-body mobility s0_k (the same
 * row's J M⁻¹ Jᵀ on its two bodies alone, joint_loops.h): ρ_k = d_k / s0_k in
 * [0, 1] (the tree's joints only take mobility away), the squared remaining
 * norm of the row in the M⁻¹ metric, ~ 3 θ² on gen fourbars.
 *
 * What it drives (joint_engine.c's error weights):
 *  - λ_k's Newton weight times min(1, ρ_k / rho_lam): λ_k has the 1/θ pole of
 *    the passage (the loads that keep a four-bar a parallelogram through its
 *    flat configuration; J_kᵀ λ_k stays finite) and its round-off grows as
 *    eps / (h θ²), while only J_kᵀ λ_k ~ θ λ_k acts on the motion;
 *  - the noise floor of the whole state near the passage: a row with gradient
 *    ~θ fixes the positions along the singular direction only to δ / θ (δ the
 *    round-off of φ, an ulp of the positions and angles), and the velocity
 *    rows then turn by δ / θ²: Newton's corrections cannot fall below ~δ / ρ,
 *    whatever the tolerance (gen fourbars --n 2 at rtol 1e-11: |δu| 4 x its
 *    tolerance at every h down to 2e-13 once a step lands at θ = 3.7e-3). */
#ifndef KANESIM_JOINT_RANK_H
#define KANESIM_JOINT_RANK_H

typedef struct {
  int nc;
  double rho_lam;         /* ρ below which λ_k's weight is scaled (default 2.5e-3: s_k = 0.05) */
  double *rho;            /* (nc) ρ_k of the last update (1 before the first) */
  double rho_min;         /* smallest ρ_k of the last update */
  double *L;              /* (nc x nc) LDLᵀ workspace */
  long checks;
} ks_jrank;

/* Workspaces for nc rows. 0 or KS_ERR_MEMORY. */
int ks_jrank_init(ks_jrank *R, int nc);

/* ρ from scale x S (S: nc x nc, column-major, symmetric; not modified) and s0 (nc). */
void ks_jrank_update(ks_jrank *R, const double *S, double scale, const double *s0);

/* The factor on λ_k's error weight: min(1, ρ_k / rho_lam). */
double ks_jrank_lam_weight(const ks_jrank *R, int k);

/* Free. */
void ks_jrank_free(ks_jrank *R);

#endif
