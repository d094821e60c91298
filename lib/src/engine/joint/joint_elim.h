/* Loop closures eliminated at their lowest common ancestor (issue 15): the
 * O(N) solution of the joint path's acceleration-level system
 *
 *   [ M(q)  −J_cᵀ ] [ x ]   [ τ ]
 *   [ J_c    0    ] [ λ ] = [ c ]
 *
 * on the spanning tree (joint_tree.h) and the closure rows (joint_loops.h),
 * never forming M or J_c. It is the articulated-body factorisation with each
 * subtree's "open" closure rows carried along: the force a subtree takes from
 * its parent is IA a + p − K Λ and the subtree's part of those rows'
 * accelerations is Kᵀ a + e + E Λ (K: d x w, E: w x w, Λ the w open rows'
 * multipliers, d = 6, or 3 in planar mode). A closure is eliminated at the node
 * where its second end is merged (its lowest common ancestor; the ground's
 * closures at a virtual root where a = 0): λ_k = E_kk⁻¹ (c_k − e_k − K_kᵀ a −
 * E_k,rest Λ_rest), which adds K_k E_kk⁻¹ K_kᵀ to the articulated inertia there
 * (constraint embedding) and Schur-complements the rows still open. E_kk, the
 * closure's own m x m block, is factored by Cholesky with symmetric pivoting:
 * a row whose pivot falls to 1e-12 of its free-body mobility is dependent on
 * the rows before it (a singular configuration) and carries no multiplier.
 * The multipliers come back on the outward sweep by back substitution, in
 * reverse order of elimination, from the factors kept at each node.
 *
 * Cost: O(Σ_nodes w³) to factor, O(Σ w²) per solve, with w the open rows at a
 * node; w depends only on the tree (the topology's tree_width), so a ladder on
 * its comb tree costs O(N). Children are merged in tree order and a closure is
 * eliminated as soon as its second end is in, so a node with many children (the
 * ground under a row of four-bars) keeps only the closures that straddle the
 * children merged so far. The symbolic part (which rows are open where, the
 * slots they use) is fixed at init: nothing is allocated in factor or solve. */
#ifndef KANESIM_JOINT_ELIM_H
#define KANESIM_JOINT_ELIM_H

#include "engine/joint/joint_loops.h"
#include "engine/joint/joint_tree.h"

/* A row's pivot in its closure's block at or below this fraction of its
 * free-body mobility: dependent on the rows eliminated before it. */
#define KS_JELIM_DEPENDENT 1e-12

typedef struct {
  ks_jtree *T;
  ks_jloops *L;
  int n, nc, ngroup;     /* tree nodes (node n: the virtual root), closure rows, closures */
  int d;                 /* spatial dimension: 6, or 3 when the tree was in planar mode at ks_jelim_init */
  int s2;                /* d², the stride of the per-node blocks below */
  int wmax;              /* most slots (open rows) at any node */
  int wfront;            /* most open rows across any tree joint */
  /* closures: the rows of each cut joint */
  int *group_adr, *group_row; /* (ngroup+1), (nc) */
  int *row_group;       /* (nc) closure of each row */
  /* symbolic program; per node 0..n ranges [beg, end) of the shared lists */
  int *child_adr, *child;      /* (n+2), (n): children in tree order (node n's: the tree roots) */
  int *own_beg, *own_end;      /* rows with an end at the node's body */
  int *own_row, *own_side, *own_slot; /* the row, which end of it (0 parent, 1 child), its slot */
  int *ev_beg, *ev_end, *ev;   /* events in order: c >= 0 merge child c, −1 − r eliminate record r */
  int *front_beg, *front_end;  /* frontier: the rows open after the node's eliminations */
  int *front_row, *front_slot, *map; /* the row, its slot at the node, its slot at the parent */
  int *nslot;                  /* (n+1) slots used at the node */
  /* elimination records (a closure eliminated at a node) */
  int nrec;
  int *rec_group, *rec_node;
  int *rec_slot_adr, *rec_slot;  /* (nrec+1): the closure's rows' slots */
  int *rec_rest_adr, *rec_rest_slot, *rec_rest_row; /* (nrec+1): the rows open beside it then */
  size_t *rec_off;             /* (nrec+1) into rec_data: E_kk⁻¹ (m x m), E_k,rest (m x r), K_k (6 x m) */
  double *rec_data;
  double *rec_g;               /* (nc, by group_row position) E_kk⁻¹ (c − e) of the last solve */
  /* per node (0..n−1) numeric data */
  size_t *node_off;            /* (n+1) into node_data: pushed K (6 x w), pushed E (w x w), Sᵀ K (6 x w) */
  double *node_data;
  double *Ia, *U, *Dinv, *dpar; /* (n x s2) pushed articulated inertia, IA S, (Sᵀ IA S)⁻¹; (n x 3) */
  double *ppush, *epush;       /* solve: pushed bias (n x 6), pushed row terms (by frontier position) */
  double *ut;                  /* (nu) τ − Sᵀ p per node */
  double *acc;                 /* (n x 6) accelerations of the outward sweep */
  double *s0;                  /* (nc) free-body mobilities at the factorisation */
  double *rho;                 /* (nc) each row's pivot over its free-body mobility (joint_rank.h's ρ) */
  double rho_min;              /* smallest ρ of the last factorisation */
  double *Sf;                  /* (n x s2) the motion subspaces of the factorisation (d x nu) */
  double *own_coef;            /* (own rows x 6) their coefficients at the factorisation */
  double inertia, armature;    /* the metric: inertia x M(q) + armature x I (default 1, 0) */
  /* work at one node */
  double *Kw, *Ew, *ew;        /* (6 x wmax) by slot, (wmax x wmax), (wmax) */
  int ndependent;              /* rows found dependent at the last factorisation */
  long nfactor, nsolve;
} ks_jelim;

/* The symbolic program for tree T (in the planar or 3-D mode it will keep)
 * and closure rows L. 0 or KS_ERR_MEMORY. */
int ks_jelim_init(ks_jelim *E, ks_jtree *T, ks_jloops *L);
/* Free it. */
void ks_jelim_free(ks_jelim *E);

/* Factor at the tree's current poses (after ks_jtree_positions and
 * ks_jloops_rows at the same q). 0, KS_ERR_SINGULAR (a joint with no inertia
 * outboard) or KS_ERR_UNSUPPORTED (the tree changed mode since init). */
int ks_jelim_factor(ks_jelim *E);

/* Use inertia x M(q) + armature x I in place of M(q) from the next
 * factorisation on (armature > 0 allows inertia = 0: the identity metric of
 * J_c J_cᵀ). With inertia = 0 the rows' mobilities are unknown: a pivot counts
 * as dependent at 1e-12 of the largest diagonal of its closure's block. */
void ks_jelim_set_metric(ks_jelim *E, double inertia, double armature);

/* out (nc) = J_c v for speeds v (nu), at the last factorisation's poses. */
void ks_jelim_rows_times(ks_jelim *E, const double *v, double *out);

/* x (nu) and λ (nc) of the system above for τ (nu) and c (nc), after
 * ks_jelim_factor; rows found dependent get λ = 0. x may alias τ. */
void ks_jelim_solve(ks_jelim *E, const double *tau, const double *c, double *x, double *lam);

#endif
