/* The simulation object shared by sim.c (the facade over the engines) and output.c (rows). */
#ifndef KANESIM_SIM_INTERNAL_H
#define KANESIM_SIM_INTERNAL_H

#include "engine/joint/joint_engine.h"
#include "kanesim/sim.h"
#include "model/maximal.h"
#include "engine/maximal/maximal_engine.h"
#include "engine/planar/planar_engine.h"
#include "model/output_frame.h"

struct ks_sim {
  const ks_model *m;
  ks_maximal_engine *me; /* the 3-D maximal engine when it runs this simulation, else NULL */
  ks_joint_engine *je;  /* the joint-coordinate engine when it runs this simulation, else NULL */
  ks_planar_engine *pe; /* the planar engine (maximal path of a planar scene), else NULL */
  double *jq, *jv;      /* (nq), (nv) the state of je or pe in maximal coordinates */
  ks_sim_options opt;
  ks_maximal eng;       /* the maximal equations: the 3-D engine's, and energies and loads of every path */
  double t;             /* time of the output state */
  ks_sim_stats st;      /* the formulation in use */
  /* output */
  int ncol;
  char **colname;       /* (ncol) */
  double *qprev;        /* (njoint x 7) last coordinates, for continuous angles */
  double *vdot, *lambda;/* (nv), (nrow_active) */
  double *lam_full;     /* (nrow) */
  ks_output_frame frame;/* the output quantities of the current row */
};

/* Build the output column names. */
int ks_sim_columns_init(ks_sim *s);

/* The output row (ks_sim's columns for model m, loads when reactions) of frame f. */
void ks_output_frame_row(const ks_model *m, int reactions, const ks_output_frame *f, double *row);

#endif
