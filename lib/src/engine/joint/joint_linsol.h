/* The Newton solver of the joint-coordinate engine: a matrix-embedded
 * SUNLinearSolver for IDA (SUNDIALS 6.4).
 *
 * IDA unknowns y = [q (nq) | u (nu) | μ (nquat)]; residual
 *   F_q = q̇ − K(q) u − 2 p μ     (the 2 p μ only in the rows of quaternion p)
 *   F_u = M(q) u̇ + C(q, u) − f(t, q, u)
 *   F_μ = |p|² − 1                (one row per quaternion: its norm, GGL-style)
 * Newton matrix ∂F/∂y + c_j ∂F/∂ẏ. The recursive modes keep
 *   [[c_j I, −K, −2P], [0, c_j M, 0], [2Pᵀ, 0, 0]]
 * plus the springs' stiffness and damping (ks_jlinsol_init_springs), and drop
 * the rest of ∂(C − f)/∂(q, u) (gravity's, the gyroscopic and velocity-product
 * terms), ∂(K u)/∂q and the μ-weighted term. δu from c_j M δu = b_u by the
 * articulated-body factorisation of M (O(N) factor, O(N) solve), then δq and δμ
 * joint by joint (a 5 x 5 block per quaternion). c_j is always IDA's current
 * one (it only scales M), so only M(q) is ever stale.
 * The dense mode is the exact fallback: the full Newton matrix by finite
 * differences of the residual, LU-factored by LAPACK (small N only).
 *
 * IDA never calls setup for a matrix-embedded solver, so solve decides itself
 * when to refresh M: after a convergence or error-test failure, when the
 * factorisation is `every` steps old (default 1: every step attempt), when a
 * step attempt needs a second Newton iteration with a matrix older than the
 * attempt (only with every > 1), at every solve
 * in the _EVERY mode, and after ks_jlinsol_invalidate. The dense matrix is
 * rebuilt at every step attempt and whenever c_j changed. Experiments:
 * KS_JOINT_DENSE_DROP=lam_q,u_q,q_q,u_u zeroes blocks of the dense matrix (∂F_λ/∂q,
 * ∂F_u/∂q, ∂F_q/∂q − c_j I, ∂F_u/∂u − c_j M) to measure what each one is worth.
 * With loop closures y = [q | u | μ | λ | μ_c] (ks_jlinsol_init_loops); each
 * refresh also measures the closure rows' conditioning from Sc (rk, joint_rank.h). */
#ifndef KANESIM_JOINT_LINSOL_H
#define KANESIM_JOINT_LINSOL_H

#include <sundials/sundials_linearsolver.h>

#include "engine/joint/joint_elim.h"
#include "engine/joint/joint_loops.h"
#include "engine/joint/joint_rank.h"
#include "engine/joint/joint_tree.h"

typedef enum {
  KS_JNEWTON_RECURSIVE = 0,  /* M(q) factored once per step attempt */
  KS_JNEWTON_RECURSIVE_EVERY, /* M(q) factored at every Newton iteration (the engine's default) */
  KS_JNEWTON_DENSE_FD         /* exact: dense finite-difference Newton matrix, LU */
} ks_jnewton_mode;

/* Residual F(t, y, ẏ) (ny); 0 ok, > 0 recoverable. */
typedef int (*ks_jres_fn)(void *data, double t, const double *y, const double *yp, double *F);

typedef struct {
  ks_jtree *T;          /* tree (its factorisation workspace is the solver's) */
  void *ida;            /* IDA memory, for c_j, the current iterate and the counters */
  int mode;             /* ks_jnewton_mode */
  long ny;
  int off_u, off_mu;
  ks_jres_fn res;       /* for the dense mode */
  void *res_data;
  long key[3];          /* IDA counters at the last refresh */
  int every;            /* refresh M after this many steps at the latest */
  long last_step;       /* IDA's step counter at the last solve */
  int fresh;            /* 0: refresh at the next solve */
  double cj_fact;       /* c_j of the dense matrix */
  double *J, *F0, *F1, *ytmp, *yptmp; /* dense mode: ny x ny column-major, ny each */
  int *ipiv;
  /* springs in the recursive Newton matrix (see ks_jlinsol_init_springs) */
  int ns;               /* springs carried, 0: none or too many (ns_model > the cap) */
  int ns_model;         /* springs of the model with stiffness or damping */
  int *sp_force;        /* (ns) their force indices */
  double *sp_x;         /* (ns x 6) their two points at the factorisation, world */
  double *sp_C, *sp_S;  /* (ns x 9) damping and stiffness blocks (row-major 3x3) */
  double *sp_W;         /* (ns x 9) C/c_j + S/c_j² of the current solve */
  double *Z;            /* (nu x 3 ns) M⁻¹ Gᵀ, column-major */
  double *H;            /* (3 ns x 3 ns) G M⁻¹ Gᵀ, column-major */
  double *sp_A, *sp_h, *sp_t; /* scratch: 3ns x 3ns, 3ns, nu */
  int *sp_piv;
  /* loop closures (see ks_jlinsol_init_loops) */
  ks_jloops *L;         /* NULL: none */
  int nc, off_lam, off_muc;
  double *Y;            /* (nu x nc) column-major: A⁻¹ J_cᵀ (M⁻¹ J_cᵀ without springs) */
  double *Sc;           /* (nc x nc) J_c Y (column-major, as the ones below) */
  double *Gc;           /* (nc x nc) J_c J_cᵀ, LU-factored */
  double *s0;           /* (nc) free-body mobility of each row at the refresh */
  ks_jrank rk;          /* the rows' conditioning from Sc at each refresh (joint_rank.h) */
  double *HJ, *HY;      /* (nc x nc) Ĥ J_cᵀ and Ĥ Y, Ĥ = ∂(J_c u)/∂q K (by differences) */
  double *S2, *GB;      /* (nc x nc) reduced λ system (LU) and (J_c J_cᵀ)⁻¹ J_c Y ysc */
  int *Sc_piv, *Gc_piv, *S2_piv;
  double cj_S;          /* c_j of Y, Sc, HY (1 without springs: then they are c_j-free), 0: stale */
  double cj_S2;         /* c_j of S2, GB; 0: stale */
  int hfull;            /* 1: Ĥ Y and Ĥ J_cᵀ in S2 too (2 nc more sweeps per refresh; KS_JOINT_HFULL=1) */
  char dense_drop[64];  /* blocks zeroed in the dense matrix (KS_JOINT_DENSE_DROP, tuning.h; experiments) */
  ks_jelim *E, *EI;     /* reduced formulation: the closures eliminated in the metrics M and I (else NULL) */
  double *ZK, *LK, *HK; /* reduced with springs: K0⁻¹ [Gᵀ; 0] (u part nu x 3ns, λ part nc x 3ns), G ZK (3ns x 3ns) */
  double *bu2;          /* (nu) reduced: the u rows' right-hand side after the springs' coupling */
  double *qref, *uref, *vref, *qtmp; /* refresh state (nq, nu), its J_c u (nc), scratch (nq) */
  double *lt, *lw, *lr; /* scratch: nu, nu, 4 nc */
  long nrefresh, nsolve, nres_fd; /* counters */
} ks_jlinsol;

/* Most springs carried in the recursive Newton matrix (a dense 3ns x 3ns solve
 * and 3ns O(N) solves per refresh); with more their terms are dropped. */
#define KS_JLINSOL_MAX_SPRINGS 32

/* The SUNLinearSolver on content d (not owned: free d with ks_jlinsol_free). */
SUNLinearSolver ks_jlinsol_new(SUNContext ctx, ks_jlinsol *d);

/* Switch mode; allocates the dense matrix when needed. Returns 0 or KS_ERR_MEMORY. */
int ks_jlinsol_set_mode(ks_jlinsol *d, int mode);

/* Carry the model's springs (stiffness k, damping c) in the recursive Newton
 * matrix: with G_s the Jacobian of spring s's point offset (ḋ = G_s u), the
 * u-block becomes c_j M + Σ G_sᵀ (C_s + S_s / c_j) G_s (C_s = c n nᵀ, S_s the
 * stiffness of the force along n, including the tension's turning term), solved
 * by the push-through (Woodbury) identity around the articulated-body solves:
 * O(N ns) per refresh and per solve. 0 or KS_ERR_MEMORY. */
int ks_jlinsol_init_springs(ks_jlinsol *d);

/* Carry the loop-closure rows of L (unknowns λ at off_lam, μ_c at off_muc, nc
 * each): with A the u-block above, the Newton matrix keeps
 *   F_q:  c_j δq − K δu − K J_cᵀ δμ_c − 2P δμ   F_u:  A δu − J_cᵀ δλ
 *   F_λ:  J_c δu + Ĥ K⁺ δq                       F_μc: J_c K⁺ δq
 * with Ĥ = ∂(J_c u)/∂q K (by forward differences of the row velocities, one O(N)
 * sweep per product), and drops ∂(J_cᵀ λ)/∂q and ∂(K J_cᵀ μ_c)/∂q (and the
 * springs' coupling through δμ_c). Ĥ is kept because its loss does not fade as
 * h -> 0 in the index-2 λ rows: without it the exact matrix itself takes 2x the
 * Newton iterations on the slider-crank and fails on Andrews' squeezer at rtol
 * 1e-10 (measured by zeroing that block of the dense FD matrix). With K⁺K = I,
 * K⁺P = 0 and t = K⁺ b_q: δu = δu0 + Y δλ (Y = A⁻¹ J_cᵀ, nc O(N) solves per
 * refresh), δμ_c from J_c J_cᵀ, δλ from a dense nc x nc reduced system (LU),
 * then δq. 0 or KS_ERR_MEMORY. */
int ks_jlinsol_init_loops(ks_jlinsol *d, ks_jloops *L, int off_lam, int off_muc);

/* The same Newton matrix with the closures eliminated (formulation reduced):
 * the dense J_c, Y, Sc and J_c J_cᵀ replaced by KKT solves on E (metric M) and
 * EI (metric I, for the μ_c rows), O(N) per refresh and per solve, the same
 * iterates up to round-off (Ĥ only as the default applies it, on the known
 * part of the correction); the springs' terms by the push-through identity
 * around the KKT solves (3 ns of them per refresh). 0 or KS_ERR_MEMORY. */
int ks_jlinsol_init_loops_reduced(ks_jlinsol *d, ks_jloops *L, ks_jelim *E, ks_jelim *EI, int off_lam, int off_muc);

/* Make the next solve refresh its matrix (the factorisation workspace was reused). */
void ks_jlinsol_invalidate(ks_jlinsol *d);

/* Free the dense workspaces. */
void ks_jlinsol_free(ks_jlinsol *d);

#endif
