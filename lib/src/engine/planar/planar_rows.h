/* The planar model: coordinates of each body in the plane, the in-plane
 * constraint rows of each joint with their gradients and Hessians, and the
 * applied generalised forces (planar_engine.h describes the engine). */
#ifndef KANESIM_PLANAR_ROWS_H
#define KANESIM_PLANAR_ROWS_H

#include "kanesim/model.h"
#include "model/planar.h"

/* Row kinds. */
typedef enum {
  KS_PROW_TRANS = 0, /* d · e, e a fixed world in-plane axis (revolute, fixed) */
  KS_PROW_PERP = 1,  /* d · w(θ_p), w ⟂ the prismatic axis, turning with the parent */
  KS_PROW_ANGLE = 2, /* θ_c − θ_p (prismatic, fixed) */
  KS_PROW_DIST = 3   /* (|d|² − L²) / (2L) */
} ks_prow_kind;

/* One in-plane row; d = P_c − P_p, P = r + Rot(θ) s (the joint-frame origins). */
typedef struct {
  int kind, joint;
  int loc[6];        /* coordinates of (x_c, y_c, θ_c, x_p, y_p, θ_p) in q, -1: none */
  double sc[2], sp[2]; /* frame origins: in-plane body offsets at θ = 0 (ground: world) */
  double e[2];       /* TRANS: the axis; PERP: w at θ_p = 0 */
  double L;          /* DIST: in-plane link length */
} ks_prow;

/* The planar model of a planar ks_model. */
typedef struct {
  const ks_model *m;
  ks_plane pl;
  int np;            /* planar coordinates (= speeds) */
  int *padr;         /* (nbody) first coordinate of body b */
  double *mdiag;     /* (np) mass, mass, I_nn */
  double *hn;        /* (nbody) constant offset along n */
  double *nbody;     /* (nbody x 3) n in body axes (constant: rotation about n) */
  double *quat0;     /* (nbody x 4) orientation at θ = 0 (the initial one) */
  int nrow;
  ks_prow *rows;     /* (nrow) */
  int nforce;        /* state-dependent force elements (springs, prismatic forces) */
  int *force_elem;   /* (nforce) model force index */
  int *force_loc;    /* (nforce x 6) body 1 / child (x, y, θ), body 2 / parent (x, y, θ) */
  double *force_s;   /* (nforce x 4) in-plane offsets of the two points (joint forces: child point, axis) */
  double *fconst;    /* (np) constant generalised forces: gravity, revolute torques */
} ks_pmodel;

/* Build from model m and plane pl. Returns 0 or KS_ERR_MEMORY. */
int ks_pmodel_init(ks_pmodel *p, const ks_model *m, const ks_plane *pl);
void ks_pmodel_free(ks_pmodel *p);

/* Planar q, v of the maximal state (qm: nq, vm: nv). */
void ks_pmodel_from_maximal(const ks_pmodel *p, const double *qm, const double *vm, double *q, double *v);
/* Maximal qm, vm of the planar state. */
void ks_pmodel_to_maximal(const ks_pmodel *p, const double *q, const double *v, double *qm, double *vm);

/* Maximal accelerations vdot (nv) of the planar ones a (np). */
void ks_pmodel_accel_to_maximal(const ks_pmodel *p, const double *a, double *vdot);

/* Row value, gradient g (6, over row->loc) and, if H is given, Hessian (6 x 6). */
void ks_prow_eval(const ks_prow *r, const double *q, double *phi, double g[6], double H[36]);
/* Whether g[z] of row r can be nonzero (0 also where loc[z] < 0). */
int ks_prow_grad_mask(const ks_prow *r, int z);
/* Whether H(z, zz) of a row kind can be nonzero (the Newton-matrix pattern). */
int ks_prow_hess_mask(int kind, int z, int zz);

/* Generalised forces f (np) at (q, v): constant part plus the elements. */
void ks_pmodel_forces(const ks_pmodel *p, const double *q, const double *v, double *f);
/* The generalised force of state-dependent element k over its loc (6 values). */
void ks_pforce_eval(const ks_pmodel *p, int k, const double *q, const double *v, double out[6]);

#endif
